# Report 2.3 "then obstacles": the 6-DOF DMP of seed_6dof.yaml with a sphere of radius 0.05 m
# whose centre [0.1, 0.1, 0.92] is 2 cm above the midpoint of the demonstrated path (which passes
# 3 cm inside the sphere). The report places no obstacle here: this one is chosen. Dynamic field of
# the 3-D experiments, lambda 5, beta 2, on the position part; the orientation is unaffected.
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
obstacles:
  - {position: [0.1, 0.1, 0.92], radius: 0.05, field: dynamic, lambda: 5, beta: 2}
