// SPDX-License-Identifier: BSD-3-Clause
#include "iiwa_sim/sim_config.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>

#include "dmpfield/config/bounds_config.hpp"
#include "dmpfield/config/schema.hpp"
#include "sim/arm_simulator.hpp"

namespace dmpfield::sim {
namespace {

namespace fs = std::filesystem;

std::string find_urdf(const ConfigNode& root, const std::string& repo_root) {
  const ConfigNode urdf = root["urdf"];
  if (!urdf.defined()) urdf.fail("the path of the robot's URDF");
  std::vector<fs::path> candidates = {root.file_path("urdf")};
  const fs::path given = urdf.as_string();
  if (given.is_relative() && !repo_root.empty()) candidates.push_back(fs::path(repo_root) / given);
  std::string tried;
  for (const fs::path& candidate : candidates) {
    std::error_code ignored;
    if (fs::is_regular_file(candidate, ignored)) return candidate.lexically_normal().string();
    tried += (tried.empty() ? "" : ", ") + candidate.string();
  }
  urdf.fail("an existing file (tried " + tried + ")");
}

std::string text(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", v);
  return buffer;
}

// The keys of one fixture map; its checks name the key, the value and the simulator's bound.
Schema<FixtureConfig> make_fixture_schema() {
  using F = FixtureConfig;
  const double size = ArmSimulator::kMaxObstacleRadius;
  Schema<F> s("table");
  s.choice("shape", &F::shape,
           {{"plane", ShapeKind::kPlane},
            {"box", ShapeKind::kBox},
            {"capsule", ShapeKind::kCapsule},
            {"sphere", ShapeKind::kSphere}},
           "the solid (EQUATIONS.md, \"Shapes\"): `plane` (the half-space behind `normal` "
           "through `position`), `box`, `capsule` or `sphere`");
  s.list("position", &F::position, ListSize::of(3), "m, world frame", Range::any(),
         "the centre (box, capsule, sphere) or a point of the plane");
  s.list("normal", &F::normal, ListSize::of(3), "", Range::any(),
         "the plane's outward normal (normalised; not all zero)")
      .when("shape", "plane");
  s.list("half_extents", &F::half_extents, ListSize::of(3), "m", Range::positive(),
         "the box's half-extents along its axes")
      .required("[0.6, 0.4, 0.02]")
      .when("shape", "box");
  s.list("rpy", &F::rpy, ListSize::of(3), "rad", Range::any(),
         "box, capsule: its frame's roll, pitch, yaw in the world (R = Rz(yaw) Ry(pitch) "
         "Rx(roll), as a URDF origin); the capsule's axis is its local z");
  s.number("radius", &F::radius, "m", Range::between(0.0, size),
           "the core's dilation: a sphere's or capsule's (> 0) radius, a box's rounding, a "
           "plane's offset along its normal")
      .absent("0 (a point, a sharp box, the plane itself); a capsule needs one > 0", "0.05");
  s.number("half_length", &F::half_length, "m", Range::between(0.0, size),
           "the capsule's half-length: its segment is position ± half_length along the local z")
      .when("shape", "capsule");
  s.validate([size](const ConfigNode& section, F& f) {
    f.given = true;
    if (f.position.norm() > ArmSimulator::kMaxObstacleDistance) {
      section["position"].fail("a point within " + text(ArmSimulator::kMaxObstacleDistance) +
                               " m of the base (the simulator's bound)");
    }
    // A zero rpy (the documented default, what config/README.md's table lists for every shape)
    // turns nothing: allowed for every shape.
    if (section.has("rpy") && f.rpy != Eigen::Vector3d::Zero() &&
        (f.shape == ShapeKind::kPlane || f.shape == ShapeKind::kSphere)) {
      section["rpy"].fail("no rpy for a " + std::string(to_string(f.shape)) +
                          " (only a box or capsule is turned)");
    }
    if (f.shape == ShapeKind::kPlane) {
      const double norm = f.normal.norm();
      if (!(norm > 1e-9)) section["normal"].fail("a non-zero vector (it is normalised)");
      f.normal /= norm;
    }
    if (f.shape == ShapeKind::kBox && (f.half_extents.array() > size).any()) {
      section["half_extents"].fail("each at most " + text(size) + " m (the simulator's bound)");
    }
    if (f.shape == ShapeKind::kCapsule && !(f.radius > 0.0)) {
      section[section.has("radius") ? "radius" : "shape"].fail_with(
          "a capsule needs radius > 0 (the segment dilated by it), radius = " + text(f.radius));
    }
  });
  return s;
}

const Schema<FixtureConfig>& fixture_schema() {
  static const Schema<FixtureConfig> schema = make_fixture_schema();
  return schema;
}

}  // namespace

Shape fixture_shape(const FixtureConfig& fixture) {
  Shape shape;
  shape.kind = fixture.shape;
  shape.centre = fixture.position;
  shape.rotation = rotation_of_rpy(fixture.rpy.x(), fixture.rpy.y(), fixture.rpy.z());
  if (fixture.shape == ShapeKind::kBox) shape.half_extents = fixture.half_extents;
  shape.radius = fixture.radius;
  if (fixture.shape == ShapeKind::kCapsule) shape.half_length = fixture.half_length;
  shape.normal = fixture.normal;
  return shape;
}

SimParameters default_sim_parameters() {
  SimParameters parameters;
  parameters.initial_q.resize(7);
  parameters.initial_q << -1.379052, -0.184313, 0.617667, -1.653402, -1.535101, -0.764581, 1.168875;
  return parameters;
}

const Schema<SimConfig>& sim_schema() {
  static const Schema<SimConfig> schema = [] {
    using C = SimConfig;
    using P = SimParameters;
    const auto physics = [](auto member) { return field(&C::physics, member); };
    Schema<C> s("top");
    s.path("urdf", &C::urdf,
           "robot model: the chain `base_link` → `tip_link` of this URDF; a relative path is "
           "looked up in the folder of this file, then in the repository (the data folder's "
           "parent)")
        .absent("required", "robots/iiwa14.urdf");
    s.string("base_link", &C::base_link, "the chain's first link (world frame)");
    s.string("tip_link", &C::tip_link, "the chain's last link (the flange)");
    s.list("initial_q", physics(&P::initial_q), ListSize::any(), "rad", Range::any(),
           "joint positions at start, one per joint, within the URDF limits");
    s.number("physics_rate", &C::physics_rate, "Hz", Range::between(10.0, 100000.0),
             "fixed physics step of 1 / physics_rate s");
    s.integer("status_every_n_steps", &C::status_every_n_steps, "", Range::between(1, 1000000),
              "IIWA_STATUS after every n-th step; in lockstep also the command period");
    s.number("watchdog_timeout", physics(&P::watchdog_timeout), "s", Range::between(1e-4, 60.0),
             "hold (zero joint velocity) when no valid command arrived for this long (sim time "
             "in lockstep, wall time in realtime mode)");
    s.number("lockstep_timeout", &C::lockstep_timeout, "s", Range::between(1e-3, 3600.0),
             "lockstep: wall time to wait for the command answering a status before stepping "
             "anyway");
    s.boolean("collision_response", physics(&P::collision_response),
              "arm–obstacle contacts: `true` pushes the arm (ODE contact joints), `false` only "
              "counts them");
    s.number("contact_friction", physics(&P::contact_friction), "", Range::between(0.0, 100.0),
             "Coulomb friction coefficient of arm–obstacle contacts");
    s.number("contact_stiffness", physics(&P::contact_stiffness), "N/m", Range::between(1.0, 1e9),
             "spring of the (soft) arm–obstacle contacts");
    s.number("contact_damping", physics(&P::contact_damping), "N s/m", Range::between(0.0, 1e9),
             "damper of the arm–obstacle contacts");
    s.choice("stepper", physics(&P::stepper),
             {{"step", Stepper::kStep}, {"quickstep", Stepper::kQuickStep}},
             "ODE integrator: `step` (dWorldStep, exact LCP) or `quickstep` (dWorldQuickStep, "
             "iterative)");
    s.path("key_file", &C::key_file,
           "the shared key (make one with `tools/keygen FILE`), the same file as the planner's "
           "`planner.key_file`: every `IIWA_STATUS` is signed with it and only commands and "
           "obstacles signed with it are taken (docs/security.md, \"Who may command the arm\"); "
           "read when "
           "iiwa-sim starts (a missing, short or group- or world-readable file: exit code 2); "
           "`iiwa-sim --key` overrides it")
        .absent("none (no key)", "keys/sim.key")
        .range_text("a regular file of 32 to 4096 bytes, mode 0600 or 0400");
    s.section("obstacle_bounds", &C::obstacle_bounds, obstacle_bounds_schema(),
              "what every obstacle must lie within: the experiment's obstacles given with "
              "`--obstacles` (else a configuration error, exit code 2) and the live `OBSTACLES` "
              "entries (else refused, counted in `IIWA_STATUS.obstacles_rejected` and logged); "
              "table `obstacle_bounds`, the keys of `planner.obstacle_bounds`: keep the two equal");
    s.section("table", &C::table, fixture_schema(),
              "the table the arm stands on, a fixed obstacle of the physics: its contacts with "
              "links 1-7 are counted in `IIWA_STATUS` like an obstacle's, the base's are not (it "
              "stands on it); not an obstacle of the planner, not in `num_obstacles` or the "
              "clearances. config/sim.yaml: the plane z = 0 under the base")
        .absent("none", "{shape: plane, position: [0, 0, 0], normal: [0, 0, 1]}");
    s.custom(
         "fixtures", "list",
         [](const ConfigNode& list, C& c) {
           if (!list.defined() || list.is_null()) return;
           if (!list.is_sequence()) list.fail("a list of maps with the keys of `table`");
           const std::vector<ConfigNode> entries = list.elements();
           if (entries.size() + 1 > static_cast<std::size_t>(ArmSimulator::kMaxFixtures)) {
             list.fail("at most " + std::to_string(ArmSimulator::kMaxFixtures - 1) +
                       " entries (the simulator's bound, with the table)");
           }
           for (const ConfigNode& entry : entries) {
             if (!entry.is_map() || entry.is_null()) entry.fail("a map with the keys of `table`");
             FixtureConfig fixture;
             fixture_schema().read(entry, fixture);
             c.fixtures.push_back(fixture);
           }
         },
         "more fixed obstacles of the physics (walls, shelves, a fence), each a map with the "
         "keys of `table`; counted in the contacts as the table")
        .absent("none", "[{shape: box, position: [0.6, 0, 0.3], half_extents: [0.2, 0.3, 0.01]}]");
    s.validate([](const ConfigNode& root, C& c) {
      c.physics.dt = 1.0 / c.physics_rate;
      c.physics.fixtures.clear();
      if (c.table.given) c.physics.fixtures.push_back(fixture_shape(c.table));
      for (const FixtureConfig& fixture : c.fixtures) {
        c.physics.fixtures.push_back(fixture_shape(fixture));
      }
      // The bounds may not pass the simulator core's own (ArmSimulator::kMaxObstacle*), which
      // keep every input to ODE in the range it handles.
      if (!root.has("obstacle_bounds")) return;
      const ConfigNode bounds = root["obstacle_bounds"];
      const ObstacleBounds& b = c.obstacle_bounds;
      const auto text = [](double v) {
        char buffer[32];
        std::snprintf(buffer, sizeof(buffer), "%g", v);
        return std::string(buffer);
      };
      if (b.max_radius > ArmSimulator::kMaxObstacleRadius && bounds.has("max_radius")) {
        bounds["max_radius"].fail("at most " + text(ArmSimulator::kMaxObstacleRadius) +
                                  " m (the simulator's bound)");
      }
      if (b.max_speed > ArmSimulator::kMaxObstacleSpeed && bounds.has("max_speed")) {
        bounds["max_speed"].fail("at most " + text(ArmSimulator::kMaxObstacleSpeed) +
                                 " m/s (the simulator's bound)");
      }
      Eigen::Vector3d farthest;
      for (int i = 0; i < 3; ++i) {
        farthest[i] = std::max(std::abs(b.workspace.min[i]), std::abs(b.workspace.max[i]));
      }
      if (farthest.norm() > ArmSimulator::kMaxObstacleDistance) {
        const char* key = bounds.has("workspace_max") ? "workspace_max" : "workspace_min";
        bounds[key].fail("a box whose corners lie within " +
                         text(ArmSimulator::kMaxObstacleDistance) +
                         " m of the base (the simulator's bound)");
      }
    });
    return s;
  }();
  return schema;
}

SimConfig parse_sim_config(const ConfigNode& root, const std::string& repo_root) {
  SimConfig config;
  config.source = root.source();
  if (!root.is_map()) root.fail("a map");
  sim_schema().read(root, config);
  config.urdf = find_urdf(root, repo_root);
  return config;
}

std::vector<TableDoc> sim_schema_tables() { return sim_schema().tables("top"); }

SimConfig load_sim_config(const std::string& path, const std::string& repo_root) {
  return parse_sim_config(ConfigNode::load(path), repo_root);
}

}  // namespace dmpfield::sim
