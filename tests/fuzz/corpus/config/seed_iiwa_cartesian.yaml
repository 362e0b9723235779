# Report 2.1.2: the end-effector path of the iiwa experiment (world frame, m). A cubic from
# [0.4, 0.4, 0.9] to [-0.2, -0.2, 1.2] with start velocity [0, 0.2, -0.1] m/s in 10 s.
# alpha_z 20, N 100, alpha_x 0.5, tau = 1 x T. No obstacle.
dmp: {alpha_z: 20, alpha_x: 0.5, n_basis: 100, time_scale: 1.0, forcing_scaling: none,
      forcing_gate: none}
demo: {type: min_accel, start: [0.4, 0.4, 0.9], goal: [-0.2, -0.2, 1.2],
       start_velocity: [0, 0.2, -0.1], goal_velocity: [0, 0, 0], duration: 10.0, dt: 0.001}
rollout: {dt: 0.001, duration: 10.0}
