# SPDX-License-Identifier: BSD-3-Clause
# A workcell (issue 18): the iiwa14 stands at the world origin on a table, with a shelf in front
# of it and a box on the table in the way. The 6-DOF motion takes the gripper from above the table
# (pointing down, at its right) into the shelf, between its two boards, pointing into the shelf.
#
#   table         the plane z = 0 (the base stands on it; the base may touch a non-sphere)
#   shelf         x 0.50 .. 0.85 m, y -0.32 .. 0.32 m: two side walls (2 cm, 0.9 m high) and two
#                 boards (2 cm) whose faces are at z = 0.40 m (lower board's top) and 0.70 m
#   box           0.12 x 0.12 x 0.55 m standing on the table at (0.45, -0.25): the straight line
#                 from start to goal passes 2.7 cm below its top
#   start         flange at (0.30, -0.45, 0.50) m pointing down; start_configuration from
#                 iiwa-kin ik --position 0.30,-0.45,0.50 --orientation 0,0,1,0
#                 --seed -0.98,0.5,0,-1.5,0,1.0,0
#   goal          flange at (0.62, 0, 0.55) m pointing along +x, 12 cm into the shelf, 15 cm from
#                 each board (iiwa-kin ik --position 0.62,0,0.55 --orientation
#                 0.7071068,0,0.7071068,0 reaches it with q within the limits)
#
# The flange's fields act on the distance to each shape's surface, every shape inflated by
# clearance_radius (the last links' radius): the box in the way has the modulation (the velocity
# turned around the solid, after Huber et al. 2019: it leads the flange over the box); the shelf's
# boards and walls a static potential (Khatib) that acts only within 5 cm of them, so that it
# leaves the goal between the boards alone (a dynamic potential, Park 2008, on both boards at
# once pushes along the velocity between them: the flange shot through the shelf); the table
# Park's dynamic potential. The whole-arm avoidance (planner.arm_avoidance, on by default) keeps
# every link at least its safety distance from every shape. iiwa-sim reads the same obstacles
# (tools/launch passes this file to it; sim.yaml's table is its own fixed plane) and counts the
# links' contacts with them.
dmp: {alpha_z: 20, alpha_x: 0.5, n_basis: 100, time_scale: 1.0, forcing_gate: after_tau, gate_window: 0.002}
demo:
  type: min_accel
  start: [0.30, -0.45, 0.50]
  goal: [0.62, 0.0, 0.55]
  start_velocity: [0, 0, 0]
  goal_velocity: [0, 0, 0]
  start_orientation: [0, 0, 1, 0]
  goal_orientation: [0.70710678, 0, 0.70710678, 0]
  time_law: cubic
  duration: 10.0
  dt: 0.001
obstacles:
  # the table top
  - {shape: plane, position: [0, 0, 0], normal: [0, 0, 1], field: dynamic, lambda: 20, beta: 2}
  # the shelf: side walls, lower and upper board
  - {shape: box, position: [0.675, -0.31, 0.45], half_extents: [0.175, 0.01, 0.45], field: static, eta: 0.0001, influence: 0.05}
  - {shape: box, position: [0.675, 0.31, 0.45], half_extents: [0.175, 0.01, 0.45], field: static, eta: 0.0001, influence: 0.05}
  - {shape: box, position: [0.675, 0, 0.39], half_extents: [0.175, 0.30, 0.01], field: static, eta: 0.0001, influence: 0.05}
  - {shape: box, position: [0.675, 0, 0.71], half_extents: [0.175, 0.30, 0.01], field: static, eta: 0.0001, influence: 0.05}
  # the box on the table, in the straight line's way
  - {shape: box, position: [0.45, -0.25, 0.275], half_extents: [0.06, 0.06, 0.275], field: modulation}
planner:
  mode: pose
  start_configuration: [-1.135397, 0.396936, 0.207681, -1.490782, -0.083753, 1.262577, -0.917992]
  kp: [55, 55, 55, 44, 44, 44]
  clearance_radius: 0.08
