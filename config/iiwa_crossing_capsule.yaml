# SPDX-License-Identifier: BSD-3-Clause
# config/iiwa_crossing_obstacle.yaml with a capsule, a person's forearm reaching across the arm's
# workspace (issue 18): radius 5 cm, 40 cm long (half_length 0.15 m), its axis along y (rpy roll
# 90 degrees), moving along its axis at 0.2 m/s on the line x = -0.1 m, z = 0.7 m of the crossing
# sphere: at y = -1.0 m at t = 0, through the elbow's region about 5 s into the DMP, past the arm's
# final pose before the end. A configured obstacle moves on each process's clock from its t = 0,
# so in lockstep the run is the same every time. Without the whole-arm avoidance links 4-7 run
# into it; with it every link stays clear of the capsule's surface (no contact) and the arm
# reaches its goal once it has passed. (The same capsule turned across its motion, axis along x,
# sweeps a 40 cm bar through the arm: the damper cannot move the links out of its way, 2085
# contacts.)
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
  - {shape: capsule, position: [-0.1, -1.0, 0.7], velocity: [0, 0.2, 0], radius: 0.05, half_length: 0.15, rpy: [1.5707963, 0, 0], field: dynamic, lambda: 20, beta: 2}
planner:
  mode: pose
  start_configuration: [-1.379052, -0.184313, 0.617667, -1.653402, -1.535101, -0.764581, 1.168875]
  kp: [55, 55, 55, 44, 44, 44]
