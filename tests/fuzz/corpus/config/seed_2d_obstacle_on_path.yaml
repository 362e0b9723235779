# Report 3.3.1: the 2-D DMP of seed_2d.yaml with a point obstacle at [-0.5, 0], on the demonstrated path (report 3.3.1, figure 3.2).
# Dynamic potential field (report eq. 3.3-3.8), lambda 10, beta 2.
dmp: {alpha_z: 50, alpha_x: 1, n_basis: 100, time_scale: 1.0, forcing_scaling: none,
      forcing_gate: none}
demo: {type: min_accel, start: [-3, 2], goal: [3, -2], start_velocity: [-1, 0],
       goal_velocity: [0, 0], duration: 5.0, dt: 0.001}
rollout: {dt: 0.001, duration: 5.0}
obstacles:
  - {position: [-0.5, 0], radius: 0.0, field: dynamic, lambda: 10, beta: 2}
