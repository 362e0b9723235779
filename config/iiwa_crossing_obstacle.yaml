# iiwa_6dof.yaml for an obstacle that crosses the whole workspace through the arm: the
# integration test sends a sphere (radius 5 cm) with `obstacle-send --rate 50 --velocity 0,0.2,0`
# from y = -0.8 m along a line at x = -0.1 m, z = 0.7 m, through the elbow's region, while the
# arm moves. The whole-arm avoidance keeps every link clear of it (no contact) and the arm
# reaches its goal once it has passed. Live obstacles get obstacle_defaults' field.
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
obstacles: []
planner:
  mode: pose
  start_configuration: [-1.379052, -0.184313, 0.617667, -1.653402, -1.535101, -0.764581, 1.168875]
  kp: [55, 55, 55, 44, 44, 44]
  obstacle_defaults: {field: dynamic, lambda: 20, beta: 2}
