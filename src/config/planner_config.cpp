// SPDX-License-Identifier: BSD-3-Clause
// GCC 12 at -O3 warns that the std::string DmpConfig::model of the value-initialised
// PlannerConfig in Schema<PlannerConfig>::doc() "may be used uninitialized": a false positive
// (GCC bug 105562 family); the TU is clean under clang and ASan.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "dmpfield/config/planner_config.hpp"

#include <stdexcept>

#include "dmpfield/config/bounds_config.hpp"
#include "dmpfield/config/data_dir.hpp"
#include "dmpfield/config/obstacle_config.hpp"
#include "dmpfield/config/schema.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"

namespace dmpfield {
namespace {

Schema<Obstacle> make_obstacle_defaults_schema() {
  Schema<Obstacle> s("planner.obstacle_defaults");
  s.include(obstacle_field_schema());
  s.validate(
      [](const ConfigNode& section, Obstacle& o) { section.checked([&] { o.validate(); }); });
  return s;
}

const Schema<Obstacle>& obstacle_defaults_schema() {
  static const Schema<Obstacle> schema = make_obstacle_defaults_schema();
  return schema;
}

Schema<ArmAvoidanceSettings> make_arm_avoidance_schema() {
  using A = ArmAvoidanceSettings;
  Schema<A> s("planner.arm_avoidance");
  s.boolean("enabled", &A::enabled,
            "switch the whole-arm avoidance on or off (the flange coupling is configured by the "
            "obstacles' gains)");
  s.number("safety_distance", &A::safety_distance, "m", Range::non_negative(),
           "d_s: no link's capsule comes closer to an obstacle's surface; below it the link is "
           "pushed away");
  s.number("influence_distance", &A::influence_distance, "m", Range::any(),
           "d_i: link–obstacle pairs further apart are ignored")
      .bound([](const A& a) { return Range::above(a.safety_distance); }, "> `safety_distance`");
  s.number("gain", &A::gain, "1/s", Range::positive(),
           "velocity damper: a link may approach an obstacle at most at `gain` (d − d_s)");
  s.number("escalation_gain", &A::escalation_gain, "1/s", Range::any(),
           "below d_s the distance must grow at least at `escalation_gain` (d_s − d)")
      .bound([](const A& a) { return Range::at_least(a.gain); }, ">= `gain`");
  s.number("joint_weight", &A::joint_weight, "m²/rad²", Range::positive(),
           "mu of the metric J^T J + mu I: how much a joint-velocity change costs against a "
           "flange deviation");
  s.validate([](const ConfigNode& section, A& a) { section.checked([&] { a.validate(); }); });
  return s;
}

const Schema<ArmAvoidanceSettings>& arm_avoidance_schema() {
  static const Schema<ArmAvoidanceSettings> schema = make_arm_avoidance_schema();
  return schema;
}

Schema<ArmDetourSettings> make_arm_detour_schema() {
  using D = ArmDetourSettings;
  Schema<D> s("planner.arm_detour");
  s.boolean("enabled", &D::enabled,
            "when the arm is held by its avoidance while the DMP waits at its goal (`pose` mode, "
            "arm avoidance on), plan a joint path round the obstacles to the goal pose and follow "
            "it (EQUATIONS.md, \"The arm's detour\"); planned off the control tick");
  s.number("clearance", &D::clearance, "m", Range::between(0.0, 0.5),
           "beyond `arm_avoidance.safety_distance`: every configuration and every edge of the "
           "path keeps it (certified by a clearance bound)");
  s.integer("max_samples", &D::max_samples, "", Range::between(1, 10000000),
            "RRT-Connect iterations before the planner reports that no detour was found");
  s.number("step", &D::step, "rad", Range::between(0.01, 3.0),
           "the longest edge the trees grow by (Euclidean norm of the joint change)");
  s.integer("shortcuts", &D::shortcuts, "", Range::between(0, 100000),
            "random shortcut attempts on the path found");
  s.number("speed_fraction", &D::speed_fraction, "", Range::between(0.01, 1.0),
           "peak joint speed along the path, share of the velocity limits (each edge a quintic "
           "blend, at rest at its ends)");
  s.integer("attempts", &D::attempts, "", Range::between(1, 1000),
            "detours planned after one start of the DMP (a detour the arm cannot follow is "
            "given up and planned again from where the arm is)");
  return s;
}

const Schema<ArmDetourSettings>& arm_detour_schema() {
  static const Schema<ArmDetourSettings> schema = make_arm_detour_schema();
  return schema;
}

Schema<PhaseStoppingSettings> make_phase_stopping_schema() {
  using S = PhaseStoppingSettings;
  Schema<S> s("planner.phase_stopping");
  s.number("position_gain", &S::position_gain, "1/m²", Range::non_negative(),
           "alpha_p on the position error e (m) of the measured control point to the DMP's: the "
           "DMP runs at 1/s of its speed, s = 1 + `position_gain` e² + `orientation_gain` θ²; "
           "1e5 halves its speed at e = 3.2 mm (EQUATIONS.md, \"Phase stopping\")")
      .note("0: off");
  s.number("orientation_gain", &S::orientation_gain, "1/rad²", Range::non_negative(),
           "on the angle θ (rad) between the measured and the DMP's orientation (`pose` mode; "
           "ignored otherwise)")
      .note("0: off");
  s.number("joint_gain", &S::joint_gain, "1/rad²", Range::non_negative(),
           "`joint` mode: s = 1 + `joint_gain` times the squared norm of q − y (measured minus "
           "the DMP's joints, rad; ignored otherwise)")
      .note("0: off");
  return s;
}

const Schema<PhaseStoppingSettings>& phase_stopping_schema() {
  static const Schema<PhaseStoppingSettings> schema = make_phase_stopping_schema();
  return schema;
}

Schema<PlannerNodeSettings> make_planner_schema() {
  using P = PlannerNodeSettings;
  Schema<P> s("planner");
  s.choice("mode", &P::mode,
           {{"pose", ControlMode::kPose},
            {"position", ControlMode::kPosition},
            {"joint", ControlMode::kJoint}},
           "`pose`: 6-DOF DMP (3-D position + orientation in `demo`) and Cartesian velocity "
           "control (report 2.9); `position`: 3-D position DMP, orientation left to the null "
           "space; `joint`: one DMP dimension per joint, q_dot = y_dot + `kp_joint` (y − q) (no "
           "obstacles)");
  s.choice("start", &P::start,
           {{"approach", StartMode::kApproach}, {"measured", StartMode::kMeasured}},
           "`approach`: move in joint space to `start_configuration`, then run the demonstration "
           "(unless the arm is part-way along it, see `reentry_distance`); `measured`: start the "
           "DMP at once from the measured pose");
  s.number("rate", &P::rate, "Hz", Range::between(1.0, 10000.0), "control ticks");
  s.path("urdf", &P::urdf,
         "the arm's URDF; read when the file is loaded, and an error (exit code 2) when it cannot "
         "be read or does not hold the chain `base_link` → `frame`")
      .absent("robots/iiwa14.urdf of the data folder", "robots/iiwa14.urdf")
      .range_text("regular file, at most 16 MiB");
  s.string("base_link", &P::base_link, "world frame of the chain");
  s.string("frame", &P::frame, "control frame (the flange)");
  s.list("tool_offset", &P::tool_offset, ListSize::of(3), "m, in `frame`", Range::any(),
         "the controlled point");
  s.list("kp", &P::kp, ListSize::of(6), "1/s", Range::non_negative(),
         "position and orientation gains (report 2.9)");
  s.number("kp_joint", &P::kp_joint, "1/s", Range::non_negative(), "joint-space tracking gain");
  s.number("damping", &P::damping, "m, rad", Range::non_negative(),
           "damping of the pseudo-inverse");
  s.number("null_space_gain", &P::null_space_gain, "1/s", Range::non_negative(),
           "joint-centring gain in the null space");
  s.number("velocity_limit_fraction", &P::velocity_limit_fraction, "", Range::between(0.01, 1.0),
           "commands are scaled to this share of the joint velocity limits");
  s.number("joint_limit_margin", &P::joint_limit_margin, "rad", Range::between(0.0, 0.5),
           "no command pushes closer to a joint limit");
  s.list("start_configuration", &P::start_configuration, ListSize::any(), "rad", Range::any(),
         "IK seed of the start pose and target of the approach")
      .absent("the measured q", "[0, 0.5, 0, -1.2, 0, 0.8, 0]");
  s.number("approach_speed_fraction", &P::approach_speed_fraction, "", Range::between(0.01, 1.0),
           "peak approach speed, share of the velocity limits");
  s.number("approach_tolerance", &P::approach_tolerance, "rad", Range::positive(),
           "max joint error to start the DMP");
  s.number("goal_tolerance_position", &P::goal_tolerance_position, "m", Range::positive(),
           "distance of the control point to the goal counted as reached");
  s.number("goal_tolerance_orientation", &P::goal_tolerance_orientation, "rad", Range::positive(),
           "angle to the goal orientation counted as reached");
  s.number("rest_tolerance", &P::rest_tolerance, "rad/s", Range::positive(),
           "max joint speed counted as at rest");
  s.number("settle_time", &P::settle_time, "s", Range::non_negative(),
           "at the goal and at rest this long before done");
  s.number("timeout", &P::timeout, "s", Range::non_negative(), "after the DMP start")
      .note("0 means 3 tau + 10");
  s.number("clearance_radius", &P::clearance_radius, "m", Range::non_negative(),
           "added to every obstacle's radius");
  s.section("obstacle_defaults", &P::obstacle_defaults, obstacle_defaults_schema(),
            "field and gains of obstacles received live: the keys of `obstacles` but for "
            "`position`, `velocity` and `radius` (table `planner.obstacle_defaults`)");
  s.choice("protocol", &P::protocol,
           {{"dmpfield", RobotProtocol::kDmpfield}, {"drake", RobotProtocol::kDrake}},
           "the messages spoken with the arm: `dmpfield` (`iiwa_status_t` in, joint-velocity "
           "commands out, one per tick) or `drake` (Drake's iiwa protocol, as drake-iiwa-driver "
           "and `tools/drake-sim`: `drake.lcmt_iiwa_status` every 5 ms in, one "
           "`drake.lcmt_iiwa_command` of joint positions out per status; `rate` must then be a "
           "multiple of 200 Hz); `dmp-planner --protocol` overrides it");
  s.path("key_file", &P::key_file,
         "the shared key (make one with `tools/keygen FILE`): every command the planner sends is "
         "signed with it, and statuses, obstacles and goals count only when signed with it "
         "(docs/security.md, \"Who may command the arm\"); read when the planner starts (a "
         "missing, short "
         "or group- or world-readable file: exit code 2); `dmp-planner --key` overrides it; not "
         "with `protocol: drake`")
      .absent("none (no key)", "keys/planner.key")
      .range_text("a regular file of 32 to 4096 bytes, mode 0600 or 0400");
  s.section("arm_avoidance", &P::arm_avoidance, arm_avoidance_schema(),
            "whole-arm avoidance (every link's capsule against every obstacle; EQUATIONS.md, "
            "\"Whole-arm avoidance\"), table `planner.arm_avoidance`; independent of the "
            "flange's DMP coupling");
  s.section("arm_detour", &P::arm_detour, arm_detour_schema(),
            "the arm's detour when its avoidance holds it short of the goal pose (a sampling "
            "planner in joint space), table `planner.arm_detour`; off by default");
  s.section("phase_stopping", &P::phase_stopping, phase_stopping_schema(),
            "phase stopping (Ijspeert et al. 2013): the DMP slows down while the measured arm "
            "lags it, e.g. while the arm avoidance overrides the flange task; table "
            "`planner.phase_stopping`, every gain 0 (off) by default");
  s.number("status_timeout", &P::status_timeout, "s", Range::between(1e-3, 10.0),
           "no valid `IIWA_STATUS` for longer: state `holding`, no motion command (in "
           "`--lockstep` at least 1 s of wall time); the motion resumes from the measured pose "
           "when statuses return");
  s.number("reentry_distance", &P::reentry_distance, "m (rad in `joint` mode)",
           Range::non_negative(),
           "a first status with the control point this near the demonstrated path, past its "
           "first 5 %, re-enters the DMP there (no approach back to the start)");
  s.integer("cycles", &P::cycles, "", Range::between(0, 1000000000),
            "`dmp.type: rhythmic`: the cycles after which the planner stops the motion (the "
            "amplitude filtered to 0, the DMP converging to its anchor at rest, then `done`; "
            "EQUATIONS.md, \"The planner's rhythmic task\"); ignored by discrete DMPs")
      .note("0: until stopped");
  s.section("obstacle_bounds", &P::obstacle_bounds, obstacle_bounds_schema(),
            "what every obstacle the planner holds must lie within: the configured `obstacles` "
            "(else a configuration error, exit code 2) and the live ones (else refused, counted "
            "and logged); table `planner.obstacle_bounds`; keep it equal to `obstacle_bounds` of "
            "`sim.yaml`");
  s.section("goal_workspace", &P::goal_workspace, workspace_box_schema(),
            "the box a `PLANNER_GOAL` position must lie in (else refused with the reason and "
            "counted), table `planner.goal_workspace`; goals beyond the arm's reach (a sphere "
            "about the shoulder, the chain's summed link lengths: 0.946 m for the iiwa 14) are "
            "refused whatever the box");
  return s;
}

// Reads the URDF once, here, so that a missing, oversized or invalid robot description is a
// configuration error naming planner.urdf (exit code 2), not a failure of the running planner;
// the chain it holds is handed to the Planner (make_planner), which reads no file.
SerialChain load_chain(const ConfigNode& section, const PlannerSettings& s) {
  if (section.has("urdf")) section.input_file("urdf", kMaxUrdfFileBytes);
  try {
    return SerialChain::from_urdf_file(s.urdf, s.base_link, s.frame);
  } catch (const std::runtime_error& error) {
    const std::string expected =
        "a URDF holding the chain " + s.base_link + " -> " + s.frame + " (" + error.what() + ")";
    if (section.has("urdf")) section["urdf"].fail(expected);
    throw ConfigError(section.source() + ": " + section.path() + ".urdf (default " + s.urdf +
                      "): expected " + expected);
  }
}

PlannerNodeSettings parse_settings(const ConfigNode& section) {
  PlannerNodeSettings s;
  s.urdf = data_dir() + "/robots/iiwa14.urdf";
  s.obstacle_defaults.position = FieldVector::Zero(3);
  s.obstacle_defaults.velocity = FieldVector::Zero(3);
  planner_schema().read(section, s);
  return s;
}

// The checks of the demonstration against the planner's mode, and the obstacles (none in joint
// mode, 3-D otherwise, within planner.obstacle_bounds: `planner` is read before `obstacles`).
void read_obstacles(const ConfigNode& value, PlannerConfig& config) {
  if (config.planner.mode == ControlMode::kJoint && value.defined() && !value.elements().empty()) {
    value.fail_with("planner.mode joint: obstacles act on a Cartesian point");
  }
  config.obstacles = parse_obstacles(value, config.planner.mode == ControlMode::kJoint ? 0 : 3);
  check_configured_obstacles(value, config.obstacles, config.planner.obstacle_bounds,
                             "planner.obstacle_bounds");
}

void check_demo_fits_mode(const ConfigNode& root, const PlannerConfig& config) {
  if (config.planner.mode != ControlMode::kJoint && config.demo.dimensions() != 3) {
    root["demo"].fail_with(
        "planner.mode " +
        std::string(config.planner.mode == ControlMode::kPose ? "pose" : "position") +
        " needs a 3-D position demonstration (m, world frame), got " +
        std::to_string(config.demo.dimensions()) + " dimensions");
  }
  // A rhythmic pose task holds its orientation: the demonstration's first one, or the flange's
  // at the start configuration.
  if (config.planner.mode == ControlMode::kPose && !config.demo.orientation &&
      config.dmp.type != DmpType::kRhythmic) {
    root["demo"].fail_with(
        "planner.mode pose needs an orientation in the demonstration (start_orientation, "
        "goal_orientation)");
  }
}

// `dmp.model` instead of `demo`: exactly one of them; the model's mode, joints and DMP must fit
// planner.mode and the chain. The model's demonstration becomes config.demo (the re-entry path),
// its parameters config.dmp.parameters, its time_scale the default of dmp.time_scale.
void read_model(const ConfigNode& root, PlannerConfig& config) {
  const ConfigNode dmp = root["dmp"];
  if (config.dmp.model.empty()) {
    if (!root.has("demo")) root["demo"].fail("a map describing the demonstration, or dmp.model");
    return;
  }
  if (root.has("demo")) {
    root["demo"].fail_with("not allowed with dmp.model (the model file holds its demonstration)");
  }
  // Loaded once, by the dmp section's reader (read_dmp_section).
  std::shared_ptr<const DmpModel> model =
      config.model ? config.model : std::make_shared<const DmpModel>(load_model_key(dmp));
  const ConfigNode key = dmp["model"];
  const std::string planner_mode = model_mode_name(model_mode(config.planner.mode));
  if (model->mode != model_mode(config.planner.mode)) {
    key.fail_with(config.dmp.model + " was learned for mode " + model_mode_name(model->mode) +
                  ", expected planner.mode " + planner_mode);
  }
  const std::vector<std::string>& joints = config.chain->joint_names();
  if (!model->joints.empty() && model->joints != joints) {
    std::string differs = std::to_string(model->joints.size()) + " joints, the chain has " +
                          std::to_string(joints.size());
    for (std::size_t i = 0; i < model->joints.size() && i < joints.size(); ++i) {
      if (model->joints[i] != joints[i]) {
        differs = "joint " + std::to_string(i + 1) + " is " + model->joints[i] +
                  ", the chain's is " + joints[i];
        break;
      }
    }
    key.fail_with(config.dmp.model + " is for another robot: " + differs + " (planner.urdf " +
                  config.planner.urdf + ")");
  }
  if (model->joints.empty() && config.planner.mode == ControlMode::kJoint) {
    key.fail_with(config.dmp.model +
                  " names no joints, expected the chain's for planner.mode joint");
  }
  const std::string mismatch =
      model_mode_mismatch(*model, model_mode(config.planner.mode), config.chain->num_joints());
  if (!mismatch.empty()) key.fail_with(config.dmp.model + ": " + mismatch);
  config.dmp.parameters = model->parameters;
  if (model->type == ModelType::kRhythmic) config.dmp.type = DmpType::kRhythmic;
  if (!dmp.has("time_scale")) config.dmp.time_scale = model->time_scale;
  config.demo = model_demonstration(*model);
  config.model = std::move(model);
}

Schema<PlannerConfig> make_top_schema() {
  Schema<PlannerConfig> s("top");
  // Read as a section, the model file first: a rhythmic model's type allows its run's keys.
  s.custom(
       "dmp", "map",
       [](const ConfigNode& v, PlannerConfig& c) { c.model = read_dmp_section(v, c.dmp); },
       "DMP parameters")
      .absent("every key at its default", "");
  s.custom(
       "demo", "map",
       [](const ConfigNode& v, PlannerConfig& c) {
         if (v.defined() && !c.dmp.model.empty()) {
           v.fail_with("not allowed with dmp.model (the model file holds its demonstration)");
         }
         if (v.defined()) c.demo = parse_demonstration(v);
       },
       "the demonstration, 3-D (m, world frame; with an orientation in `pose` mode) or one "
       "dimension per joint (rad, `joint` mode)")
      .absent("required unless dmp.model is given (then not allowed)", "");
  s.custom(
       "planner", "map",
       [](const ConfigNode& v, PlannerConfig& c) {
         c.planner = parse_settings(v);
         c.chain = std::make_shared<const SerialChain>(load_chain(v, c.planner));
       },
       "the planner's settings (table `planner`)")
      .absent("every key at its default", "");
  s.custom("obstacles", "list of maps", read_obstacles,
           "permanent obstacles (3-D, world frame, m, within `planner.obstacle_bounds`; none in "
           "`joint` mode)")
      .absent("none", "");
  s.validate(read_model);
  s.validate(check_demo_fits_mode);
  return s;
}

const Schema<PlannerConfig>& top_schema() {
  static const Schema<PlannerConfig> schema = make_top_schema();
  return schema;
}

}  // namespace

const Schema<PlannerNodeSettings>& planner_schema() {
  static const Schema<PlannerNodeSettings> schema = make_planner_schema();
  return schema;
}

PlannerConfig parse_planner_config(const ConfigNode& root) {
  PlannerConfig config;
  top_schema().read(root, config);
  if (config.dmp.type == DmpType::kRhythmic) {
    if (config.planner.mode == ControlMode::kJoint) {
      root["dmp"]["type"].fail(
          "discrete in planner.mode joint (a rhythmic DMP runs in pose or "
          "position mode, on the control point)");
    }
    if (config.dmp.rhythmic.anchor.size() != 0 && config.dmp.rhythmic.anchor.size() != 3) {
      root["dmp"]["anchor"].fail("3 numbers (m, world frame: the control point's anchor)");
    }
  }
  // The planner's stall check takes the dmp section's keys (NaN when absent: its defaults).
  config.planner.stall_speed = config.dmp.stall_speed;
  config.planner.stall_time = config.dmp.stall_time;
  config.planner.stall_goal_tolerance = config.dmp.goal_tolerance;
  return config;
}

std::vector<TableDoc> planner_schema_tables() {
  std::vector<TableDoc> tables = {top_schema().doc("top"), dmp_schema().doc("dmp")};
  for (TableDoc& table : demo_tables()) tables.push_back(std::move(table));
  tables.push_back(obstacle_schema().doc("obstacles"));
  for (TableDoc& table : planner_schema().tables("planner")) tables.push_back(std::move(table));
  return tables;
}

PlannerConfig load_planner_config(const std::string& path) {
  return parse_planner_config(ConfigNode::load(path));
}

PlannerDmp learn_planner_dmp(const PlannerConfig& config) {
  if (!config.chain) throw std::invalid_argument("PlannerConfig: no chain (not loaded)");
  if (config.model) {
    // Loaded without learning: the model's DMP, its demonstration as the re-entry path.
    const DmpModel& model = *config.model;
    const std::string mismatch =
        model_mode_mismatch(model, model_mode(config.planner.mode), config.chain->num_joints());
    if (!mismatch.empty() || !model.demo_position) {
      throw std::invalid_argument("dmp.model: " +
                                  (mismatch.empty() ? "no position part" : mismatch));
    }
    PlannerDmp learned;
    learned.pose = model.pose;
    learned.dmp = model.position;
    learned.rhythmic = model.rhythmic;
    if (model.rhythmic) {  // dmp.amplitude and dmp.anchor as with a demonstration
      learned.amplitude = config.dmp.rhythmic.amplitude;
      learned.anchor = config.dmp.rhythmic.anchor;
    }
    if (model.rhythmic && config.planner.mode == ControlMode::kPose && model.demo_orientation &&
        !model.demo_orientation->q.empty()) {
      learned.held_orientation = model.demo_orientation->q.front().normalized();
    }
    learned.time_scale = config.dmp.time_scale;
    learned.path = model.demo_position->y;
    learned.times = model.demo_position->t;
    return learned;
  }
  if (config.dmp.type == DmpType::kRhythmic) {
    const Eigen::VectorXd anchor = config.dmp.rhythmic.anchor;
    return learn_rhythmic_planner_dmp(config.planner.mode, rhythmic_parameters(config.dmp),
                                      config.dmp.rhythmic.period, config.demo.position,
                                      config.demo.orientation, config.dmp.time_scale,
                                      config.dmp.rhythmic.amplitude, anchor);
  }
  return learn_planner_dmp(config.planner.mode, config.dmp.parameters, config.demo.position,
                           config.demo.orientation, config.dmp.time_scale,
                           config.chain->num_joints());
}

Planner make_planner(const PlannerConfig& config) {
  return Planner(config.planner, learn_planner_dmp(config), *config.chain, config.obstacles);
}

}  // namespace dmpfield
