# The arm's detour (planner.arm_detour; EQUATIONS.md, "The arm's detour") on the report's 6-DOF
# motion of iiwa_6dof.yaml: two spheres near the wrist's path, scenario #101 of
# `dmp-scenarios --family iiwa --count 1000 --seed 1` (its 2-sphere case that the modulation
# field and the arm avoidance alone end `stalled`: link 5 held 0.030 m from a sphere, the flange
# 0.47 m short of the goal, while the DMP waits at its goal). With the detour the planner plans a
# joint path round the spheres to the goal pose and follows it: done, no contact.
# World frame, m, [w, x, y, z]. Run: tools/launch config/iiwa_detour.yaml --lockstep
dmp: {alpha_z: 20, alpha_x: 0.5, n_basis: 100, time_scale: 1.0, forcing_gate: after_tau, gate_window: 0.002}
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
obstacles:
  - {position: [-0.0771, 0.1210, 0.8909], radius: 0.066, field: modulation}
  - {position: [0.1534, 0.1958, 0.7537], radius: 0.062, field: modulation}
planner:
  mode: pose
  # The arm starts at the start configuration, where link 3 is 5 mm from the second sphere
  # (inside the safety distance, pushed out from there): the DMP starts at once from the measured
  # pose, as in dmp-scenarios, since an approach back to that configuration would be held.
  start: measured
  start_configuration: [-1.379052, -0.184313, 0.617667, -1.653402, -1.535101, -0.764581, 1.168875]
  kp: [55, 55, 55, 44, 44, 44]
  arm_detour: {enabled: true}
