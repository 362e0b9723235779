# The report's joint-space DMP (section 2.1.3), closed loop over LCM: each of the 7 joints follows
# sin(t) (amplitude 1 rad, 1 / (2 pi) Hz) for 3 pi / 2 s, from 0 through 1 to -1 rad, at rest at
# the end; alpha_z 10, N 1000, alpha_x 0.5. The planner approaches q = 0 first, then commands
# q_dot = dy/dt + kp_joint (y - q). The forcing gate ends the motion at rest at -1 rad.
dmp: {alpha_z: 10, alpha_x: 0.5, n_basis: 1000, time_scale: 1.0, forcing_gate: after_tau, gate_window: 0.002}
demo:
  type: sine
  amplitude: [1, 1, 1, 1, 1, 1, 1]
  frequency: [0.15915494309189535, 0.15915494309189535, 0.15915494309189535,
              0.15915494309189535, 0.15915494309189535, 0.15915494309189535,
              0.15915494309189535]
  duration: 4.71238898038469
  dt: 0.001
planner:
  mode: joint
  kp_joint: 10
