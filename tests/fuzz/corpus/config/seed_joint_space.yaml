# Report 2.1.3: joint-space DMP, each of the 7 iiwa joints follows sin(t) (rad): amplitude 1,
# frequency 1 / (2 pi) Hz. The report gives no duration: 3 pi / 2 s, so that the motion ends at
# rest (at -1 rad). alpha_z 10, N 1000, alpha_x 0.5, tau = 1 x T. No obstacle.
dmp: {alpha_z: 10, alpha_x: 0.5, n_basis: 1000, time_scale: 1.0, forcing_scaling: none,
      forcing_gate: none}
demo:
  type: sine
  amplitude: [1, 1, 1, 1, 1, 1, 1]
  frequency: [0.15915494309189535, 0.15915494309189535, 0.15915494309189535,
              0.15915494309189535, 0.15915494309189535, 0.15915494309189535,
              0.15915494309189535]
  duration: 4.71238898038469
  dt: 0.001
rollout: {dt: 0.001, duration: 4.71238898038469}
