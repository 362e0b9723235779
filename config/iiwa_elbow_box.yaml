# SPDX-License-Identifier: BSD-3-Clause
# config/iiwa_elbow_obstacle.yaml with a box instead of its sphere (issue 18): a 10 cm cube, turned
# by 0.5 rad about z, moving at 0.1 m/s along -y straight at the elbow on the sphere's line (the
# height of link 4, crossed by it about 5 s into the run). Without the whole-arm avoidance the
# elbow runs into it; with it every link keeps its safety distance from the cube's surface (the
# distance to the box, not to an enclosing sphere) and the arm reaches the goal after it has
# passed. iiwa-sim reads the same box (an ODE box moving from t = 0 of its clock).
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
  - {shape: box, position: [-0.207, 0.649, 0.657], velocity: [0, -0.1, 0], half_extents: [0.05, 0.05, 0.05], rpy: [0, 0, 0.5], field: dynamic, lambda: 20, beta: 2}
planner:
  mode: pose
  start_configuration: [-1.379052, -0.184313, 0.617667, -1.653402, -1.535101, -0.764581, 1.168875]
  kp: [55, 55, 55, 44, 44, 44]
