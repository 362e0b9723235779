# SPDX-License-Identifier: BSD-3-Clause
# Issue 19: wiping a table round a bottle. A rhythmic DMP (Ijspeert et al. 2013; EQUATIONS.md,
# "Rhythmic DMPs" and "The planner's rhythmic task") of the flange circling in the horizontal plane
# z = 0.30 m, radius 0.12 m about [0.56, 0, 0.30], period 2.5 s, learned from a 3-period `sine`
# demonstration. The flange's orientation is held pointing down (the flange's at
# start_configuration: its z axis along -z of the world). A bottle stands on the table (z = 0) at
# the circle's +y side: a capsule of radius 4 cm, its axis along z at [0.56, 0.15], 34 cm tall
# (half_length 0.13 m, centre at z = 0.17 m): the circle would cut 1 cm into it (4 cm with the
# planner's clearance_radius). The modulation field (its reach 2 radii, so it acts on the part of
# the circle near the bottle) bends the flange's path round it and the whole-arm avoidance (on by
# default) keeps the links, wider than the flange, off its top; the same way every cycle: the
# obstacle is still, so the cycles after the first repeat (the DMP with a still field runs on a
# limit cycle; planner_rhythmic and integration_rhythmic measure it). After 10
# cycles the planner stops: the amplitude is filtered to 0 and the flange comes to rest at the
# anchor, then `done`. iiwa-sim reads the same bottle. config/iiwa_wiping_crossing.yaml is the same
# wiping with a sphere crossing it instead.
dmp: {type: rhythmic, alpha_z: 25, n_basis: 50, period: 2.5}
demo: {type: sine, amplitude: [0.12, 0.12, 0], frequency: [0.4, 0.4, 0],
       phase: [0, 1.5707963267948966, 0], offset: [0.56, 0, 0.30], duration: 7.5, dt: 0.001}
obstacles:
  - {shape: capsule, position: [0.56, 0.15, 0.17], half_length: 0.13, radius: 0.04,
     field: modulation, modulation_reach: 2}
planner:
  mode: pose
  cycles: 10
  start_configuration: [0, 0.6, 0, -1.6, 0, 0.9415926535897932, 0]
  kp: [55, 55, 55, 44, 44, 44]
  clearance_radius: 0.03
