# config/iiwa_6dof.yaml with a static sphere that the demonstrated path cuts through: radius 5 cm,
# centre [-0.006, 0.234, 0.94], 2 cm off the path at 70 % of its length, which passes 3 cm inside
# the sphere. Without coupling the arm runs through it (its last links by 9 cm). The planner's
# dynamic field (Park 2008, lambda 20, beta 2) acts on the DMP's position state at the flange;
# clearance_radius inflates the sphere in the field by the radius of the arm's last links so that
# the links, not only the flange's centre, stay clear. iiwa-sim reads the same obstacle list
# (tools/launch passes this file to it) and counts contacts with every link.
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
  - {position: [-0.006, 0.234, 0.94], radius: 0.05, field: dynamic, lambda: 20, beta: 2}
planner:
  mode: pose
  start_configuration: [-1.379052, -0.184313, 0.617667, -1.653402, -1.535101, -0.764581, 1.168875]
  kp: [55, 55, 55, 44, 44, 44]
  clearance_radius: 0.08
