# The report's 3-D obstacle experiment (section 3.3.2) scaled into the iiwa's workspace, closed
# loop over LCM. The report's cubic from [3, 2, 3] to [-4, -5, -3] with start velocity
# [-1, 0, -1.3] and a point obstacle at the origin becomes, at scale 0.06 about the centre
# c = [0.5, 0, 0.7] m: a cubic from c + 0.06 [3, 2, 3] to c + 0.06 [-4, -5, -3] with start
# velocity 0.06 [-1, 0, -1.3] m/s in 5 s, and a sphere of radius 3 cm at c, which the
# demonstrated path passes 1.6 cm from (inside it). Position mode, alpha_z 30, N 100,
# alpha_x 3 and the dynamic field lambda 5, beta 2 as in the report's 3-D experiments;
# clearance_radius inflates the sphere in the field by the radius of the arm's last links.
# Without the coupling the arm's last links run 7 cm into the sphere.
dmp: {alpha_z: 30, alpha_x: 3, n_basis: 100, time_scale: 1.0, forcing_gate: after_tau, gate_window: 0.002}
demo: {type: min_accel, start: [0.68, 0.12, 0.88], goal: [0.26, -0.3, 0.52],
       start_velocity: [-0.06, 0, -0.078], goal_velocity: [0, 0, 0], duration: 5.0, dt: 0.001}
obstacles:
  - {position: [0.5, 0.0, 0.7], radius: 0.03, field: dynamic, lambda: 5, beta: 2}
planner:
  mode: position
  start_configuration: [0.3, 0.5, 0.0, -1.2, 0.0, 1.2, 0.0]
  kp: [55, 55, 55, 44, 44, 44]
  clearance_radius: 0.08
