# iiwa_6dof.yaml with a static sphere (radius 5 cm) where link 3 swings out in the middle of the
# motion, 0.4 m or more from the flange's path: the flange's DMP coupling hardly acts on it, and
# without the whole-arm avoidance link 3 runs into it. With it the arm goes around with its
# elbow (the flange deviates from the DMP while it must) and reaches the goal.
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
  - {position: [-0.24, 0.16, 0.52], radius: 0.05, field: dynamic, lambda: 20, beta: 2}
planner:
  mode: pose
  start_configuration: [-1.379052, -0.184313, 0.617667, -1.653402, -1.535101, -0.764581, 1.168875]
  kp: [55, 55, 55, 44, 44, 44]
