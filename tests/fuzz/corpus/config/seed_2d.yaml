# Report 2.1.1: 2-D DMP of a cubic from [-3, 2] to [3, -2] with start velocity [-1, 0] in 5 s.
# alpha_z 50, N 100, alpha_x 1, tau = 1 x T. No obstacle.
dmp: {alpha_z: 50, alpha_x: 1, n_basis: 100, time_scale: 1.0, forcing_scaling: none,
      forcing_gate: none}
demo: {type: min_accel, start: [-3, 2], goal: [3, -2], start_velocity: [-1, 0],
       goal_velocity: [0, 0], duration: 5.0, dt: 0.001}
rollout: {dt: 0.001, duration: 5.0}
