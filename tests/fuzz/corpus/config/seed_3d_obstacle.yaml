# Report 3.3.2: 3-D obstacle avoidance. A cubic from [3, 2, 3] to [-4, -5, -3] with start
# velocity [-1, 0, -1.3]; the report gives no duration: 5 s, as in its other 3-D experiment
# (2.1.2), whose DMP parameters it reuses (alpha_z 30, N 100, alpha_x 3). A point obstacle at the
# origin, dynamic field lambda 5, beta 2.
dmp: {alpha_z: 30, alpha_x: 3, n_basis: 100, time_scale: 1.0, forcing_scaling: none,
      forcing_gate: none}
demo: {type: min_accel, start: [3, 2, 3], goal: [-4, -5, -3], start_velocity: [-1, 0, -1.3],
       goal_velocity: [0, 0, 0], duration: 5.0, dt: 0.001}
rollout: {dt: 0.001, duration: 5.0}
obstacles:
  - {position: [0, 0, 0], velocity: [0, 0, 0], radius: 0.0, field: dynamic, lambda: 5, beta: 2}
