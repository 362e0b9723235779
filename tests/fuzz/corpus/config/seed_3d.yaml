# Report 2.1.2: 3-D DMP of a cubic from [-3, -1, 1] to [2, 3, 2] with start velocity [0, 0, -2]
# in 5 s. alpha_z 30, N 100, alpha_x 3, tau = 1 x T. No obstacle.
dmp: {alpha_z: 30, alpha_x: 3, n_basis: 100, time_scale: 1.0, forcing_scaling: none,
      forcing_gate: none}
demo: {type: min_accel, start: [-3, -1, 1], goal: [2, 3, 2], start_velocity: [0, 0, -2],
       goal_velocity: [0, 0, 0], duration: 5.0, dt: 0.001}
rollout: {dt: 0.001, duration: 5.0}
