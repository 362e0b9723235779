# Report 2.3: 6-DOF DMP (a 3-D position DMP and a quaternion DMP on one phase) of the iiwa's end
# effector, world frame (m, [w, x, y, z]). Position: a cubic from [0.4, -0.2, 0.8] to
# [-0.2, 0.4, 1.0], at rest at both ends. Orientation: a SLERP from the report's
# [-0.17494102, 0.68512454, -0.17494102, 0.68512454] to [0.2474, -0.1, 0.1, 0.9689], both written
# [x, y, z, w] (PyBullet). The goal's norm is 1.00994: it is written here normalised.
# The report gives neither the DMP parameters nor the duration: those of its iiwa Cartesian
# experiment (alpha_z 20, N 100, alpha_x 0.5, 10 s), with the cubic time law on the SLERP so that
# the orientation, like the position, starts and ends at rest.
dmp: {alpha_z: 20, alpha_x: 0.5, n_basis: 100, time_scale: 1.0, forcing_scaling: none,
      forcing_gate: none}
demo:
  type: min_accel
  start: [0.4, -0.2, 0.8]
  goal: [-0.2, 0.4, 1.0]
  start_velocity: [0, 0, 0]
  goal_velocity: [0, 0, 0]
  start_orientation: [0.68512454, -0.17494102, 0.68512454, -0.17494102]
  goal_orientation: [0.9593662, 0.24496563, -0.09901602, 0.09901602]
  time_law: cubic
  duration: 10.0
  dt: 0.001
rollout: {dt: 0.001, duration: 10.0}
