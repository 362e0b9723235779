# iiwa-sim configuration. Every key is optional except urdf; unknown keys are errors. The reference
# of every key (type, unit, default, range) is config/README.md's `sim.yaml` table
# (`iiwa-sim --print-schema`).
# Paths are relative to this file's folder, else to the repository root.

# Robot model: the chain base_link -> tip_link of this URDF.
urdf: robots/iiwa14.urdf
base_link: iiwa_link_0
tip_link: iiwa_link_ee

# Joint positions at start (rad), one per joint, within the URDF limits. This is the first of the
# two start configurations in docs/iiwa.md (flange at the report's 6-DOF start
# pose, inside the joint limits along the straight motion).
initial_q: [-1.379052, -0.184313, 0.617667, -1.653402, -1.535101, -0.764581, 1.168875]

# Fixed physics step of 1 / physics_rate s (Hz, 10..100000).
physics_rate: 1000
# ODE integrator: step (dWorldStep, exact LCP) or quickstep (dWorldQuickStep, iterative).
stepper: step
# IIWA_STATUS after every n-th step (1..1000000); in lockstep also the command period.
status_every_n_steps: 1

# Hold (zero joint velocity) when no valid command arrived for this long (s; sim time in
# lockstep, wall time in realtime mode).
watchdog_timeout: 0.05
# Lockstep: wall time (s) to wait for the command answering a status before stepping anyway.
lockstep_timeout: 1.0

# Arm-obstacle contacts: true pushes the arm (ODE contact joints), false only counts them.
collision_response: true
# Arm-obstacle contacts are spring-dampers: stiffness (N/m, 1..1e9) and damping (N s/m, 0..1e9).
# With these values an obstacle pushes harder than the motors (up to their effort limits) can
# resist once it is a few cm deep in a link.
contact_stiffness: 1.0e5
contact_damping: 1.0e3
# Coulomb friction coefficient of arm-obstacle contacts (0..100).
contact_friction: 0.5

# Message authentication (docs/security.md, "Who may command the arm"): the shared key file (tools/keygen
# FILE; 32 to 4096 bytes, mode 0600 or 0400), the same file as the planner's planner.key_file.
# Every IIWA_STATUS is then signed and only signed commands and obstacles are taken; a missing,
# short or group- or world-readable file is an error (exit code 2). iiwa-sim --key overrides it.
# Absent (the default): no key.
# key_file: /etc/dmpfield/lcm.key

# What every obstacle must lie within, world frame: the experiment's obstacles given with
# --obstacles (else a configuration error, exit code 2) and the live OBSTACLES entries (else
# refused, counted in IIWA_STATUS.obstacles_rejected and logged). Keep them equal to the planner's
# planner.obstacle_bounds (config/README.md). max_radius (m, > 0), workspace_min / workspace_max
# (m, the box the centre must lie in, min below max on each axis), max_speed (m/s, > 0).
obstacle_bounds:
  max_radius: 1.0
  workspace_min: [-3, -3, -1]
  workspace_max: [3, 3, 3]
  max_speed: 5.0

# The table the arm stands on: a fixed obstacle of the physics (config/README.md, `table`). The
# iiwa's base frame stands on the plane z = 0; contacts of links 1-7 with it are counted in
# IIWA_STATUS like an obstacle's (the base's are not: it stands on it). It is not an obstacle of the
# planner (not in num_obstacles or the clearances). Shapes: plane (position, normal, radius = offset),
# box (position, half_extents, rpy, radius = rounding), capsule (position, half_length along the
# local z, rpy, radius) or sphere (position, radius).
table: {shape: plane, position: [0, 0, 0], normal: [0, 0, 1]}
# More fixed obstacles, each a map with the keys of table (none here), e.g. a shelf board:
# fixtures:
#   - {shape: box, position: [0.6, 0, 0.3], half_extents: [0.2, 0.3, 0.01]}
