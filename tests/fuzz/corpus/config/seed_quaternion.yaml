# Report 2.2.1: orientation DMP with unit quaternions [w, x, y, z] learning a SLERP linear in time
# (report eq. 2.8) from [0.70710678, 0, -0.70710678, 0] to
# [0.37796447, 0.75592895, 0.37796447, -0.37796447]: a rotation of exactly 180 degrees.
# The report gives neither the DMP parameters nor the duration: those of the 2-D experiment
# (alpha_z 50, N 100, alpha_x 1) and 5 s.
dmp: {alpha_z: 50, alpha_x: 1, n_basis: 100, time_scale: 1.0, forcing_scaling: none,
      forcing_gate: none}
demo:
  type: slerp
  start_orientation: [0.70710678, 0, -0.70710678, 0]
  goal_orientation: [0.37796447, 0.75592895, 0.37796447, -0.37796447]
  time_law: linear
  duration: 5.0
  dt: 0.001
rollout: {dt: 0.001, duration: 5.0}
