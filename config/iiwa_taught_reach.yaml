# SPDX-License-Identifier: BSD-3-Clause
# A taught motion run from its model file (docs/teaching.md, "Teaching a motion"): the 6-DOF DMP
# that dmp-learn learned from the recorded reach demos/reach_joints.csv
#   (cd config && ../build/bin/dmp-learn demos/reach_joints.csv --out models/reach.json
#    --rate 50 --window 9)
# loaded without learning; dmp.time_scale 1.5 runs it 1.5 times slower than taught.
dmp: {model: models/reach.json, time_scale: 1.5}
planner:
  mode: pose
  # The recording's first joint positions: the approach phase moves there.
  start_configuration: [0, 0.5, 0, -1.2, 0, 0.8, 0]
