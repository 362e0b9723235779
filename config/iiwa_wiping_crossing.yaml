# SPDX-License-Identifier: BSD-3-Clause
# Issue 19: config/iiwa_wiping.yaml's wiping (a rhythmic DMP, Ijspeert et al. 2013; EQUATIONS.md,
# "Rhythmic DMPs" and "The planner's rhythmic task"; the flange circling in the horizontal plane
# z = 0.30 m, radius 0.12 m about [0.56, 0, 0.30], period 2.5 s, the orientation held pointing down)
# with a moving obstacle instead of a still one: a sphere of radius 5 cm crosses the wiping area at
# 0.1 m/s along -y through the circle's centre. The modulation field keeps the flange out of it and
# the whole-arm avoidance (on by default) the links; while it crosses (cycles 2-6) each cycle differs
# from the one before by up to 0.12 m (the environment changes from cycle to cycle), and the cycles
# a full period after it last acted repeat within 1 mm (integration_rhythmic). After 10 cycles the
# planner stops: the amplitude is filtered to 0 and the flange comes to rest at the anchor, then
# `done`. iiwa-sim reads the same obstacle (moving from t = 0 of its clock).
dmp: {type: rhythmic, alpha_z: 25, n_basis: 50, period: 2.5}
demo: {type: sine, amplitude: [0.12, 0.12, 0], frequency: [0.4, 0.4, 0],
       phase: [0, 1.5707963267948966, 0], offset: [0.56, 0, 0.30], duration: 7.5, dt: 0.001}
obstacles:
  - {position: [0.56, 1.5, 0.30], velocity: [0, -0.1, 0], radius: 0.05, field: modulation,
     modulation_reach: 5}
planner:
  mode: pose
  cycles: 10
  start_configuration: [0, 0.6, 0, -1.6, 0, 0.9415926535897932, 0]
  kp: [55, 55, 55, 44, 44, 44]
  clearance_radius: 0.03
