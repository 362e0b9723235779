# The report's 6-DOF motion (section 2.3) on the simulated iiwa 14, closed loop over LCM:
# dmp-planner and iiwa-sim (which reads its obstacles list) via tools/launch. World frame, m, [w, x, y, z].
# Position: a cubic from [0.4, -0.2, 0.8] to [-0.2, 0.4, 1.0] in 10 s, at rest at both ends.
# Orientation: a SLERP (cubic time law) from [0.68512454, -0.17494102, 0.68512454, -0.17494102]
# to the report's [0.9689, 0.2474, -0.1, 0.1] (norm 1.00994, written here normalised).
# alpha_z 20, N 100, alpha_x 0.5 as in the report's iiwa experiments, with the forcing gate: with
# alpha_x = 0.5 the phase is still 0.61 at t = tau and the ungated DMP leaves the goal after it.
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
planner:
  mode: pose
  # The start configuration (docs/iiwa.md, "The start configuration"): an IK solution of the start pose from
  # which the whole motion stays inside the joint limits. The approach phase moves there.
  start_configuration: [-1.379052, -0.184313, 0.617667, -1.653402, -1.535101, -0.764581, 1.168875]
  kp: [55, 55, 55, 44, 44, 44]
  # An arm that the whole-arm avoidance holds short of the goal pose while the DMP waits at its
  # goal plans a joint path round the obstacles and follows it (EQUATIONS.md, "The arm's detour");
  # dmp-scenarios' iiwa family runs with this file's planner ("--detour off": without it).
  arm_detour: {enabled: true}
