# The report's 3-D end-effector motion on the iiwa (section 2.1.2), closed loop over LCM: a cubic
# from [0.4, 0.4, 0.9] to [-0.2, -0.2, 1.2] m (world frame, flange) with start velocity
# [0, 0.2, -0.1] m/s in 10 s; alpha_z 20, N 100, alpha_x 0.5. Position mode: the DMP moves the
# flange's position, its orientation is left to the null space. The goal is at 98 % of the arm's
# reach. The forcing gate ends the motion at rest at the goal (without it the DMP leaves the goal
# by up to 8 cm after tau).
dmp: {alpha_z: 20, alpha_x: 0.5, n_basis: 100, time_scale: 1.0, forcing_gate: after_tau, gate_window: 0.002}
demo: {type: min_accel, start: [0.4, 0.4, 0.9], goal: [-0.2, -0.2, 1.2],
       start_velocity: [0, 0.2, -0.1], goal_velocity: [0, 0, 0], duration: 10.0, dt: 0.001}
planner:
  mode: position
  # IK seed of the start position (the start orientation is the seed's).
  start_configuration: [-0.13, -0.184313, 0.617667, -1.653402, -1.535101, -0.764581, 1.168875]
  kp: [55, 55, 55, 44, 44, 44]
