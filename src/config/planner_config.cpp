#include "dmpfield/config/planner_config.hpp"

#include <stdexcept>

#include "dmpfield/config/bounds_config.hpp"
#include "dmpfield/config/data_dir.hpp"
#include "dmpfield/config/key_table.hpp"
#include "dmpfield/config/obstacle_config.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"

namespace dmpfield {
namespace {

using Key = KeyReader<PlannerSettings>;

Obstacle parse_obstacle_defaults(const ConfigNode& section) {
  Obstacle defaults;
  defaults.position = FieldVector::Zero(3);
  defaults.velocity = FieldVector::Zero(3);
  parse_field(section, {}, defaults);
  section.checked([&] { defaults.validate(); });
  return defaults;
}

ArmAvoidanceSettings parse_arm_avoidance(const ConfigNode& section) {
  ArmAvoidanceSettings a;
  section.reject_unknown_keys({"enabled", "safety_distance", "influence_distance", "gain",
                               "escalation_gain", "joint_weight"});
  a.enabled = section.boolean("enabled", a.enabled);
  a.safety_distance = section.number("safety_distance", a.safety_distance, Range::non_negative());
  a.influence_distance =
      section.number("influence_distance", a.influence_distance, Range::above(a.safety_distance));
  a.gain = section.number("gain", a.gain, Range::positive());
  a.escalation_gain = section.number("escalation_gain", a.escalation_gain, Range::at_least(a.gain));
  a.joint_weight = section.number("joint_weight", a.joint_weight, Range::positive());
  section.checked([&] { a.validate(); });
  return a;
}

// The keys of the `planner` section (config/README.md documents each): the allowed-key check and
// the parsing both come from this list.
const Key kPlannerKeys[] = {
    {"mode",
     [](const ConfigNode& v, PlannerSettings& s) {
       s.mode = v.as_choice<ControlMode>({{"pose", ControlMode::kPose},
                                          {"position", ControlMode::kPosition},
                                          {"joint", ControlMode::kJoint}});
     }},
    {"start",
     [](const ConfigNode& v, PlannerSettings& s) {
       s.start = v.as_choice<StartMode>(
           {{"approach", StartMode::kApproach}, {"measured", StartMode::kMeasured}});
     }},
    {"rate", [](const ConfigNode& v,
                PlannerSettings& s) { s.rate = v.as_number(Range::between(1.0, 10000.0)); }},
    {"urdf",
     [](const ConfigNode& v, PlannerSettings& s) { s.urdf = v.resolve_path(v.as_string()); }},
    {"base_link", [](const ConfigNode& v, PlannerSettings& s) { s.base_link = v.as_string(); }},
    {"frame", [](const ConfigNode& v, PlannerSettings& s) { s.frame = v.as_string(); }},
    {"tool_offset",
     [](const ConfigNode& v, PlannerSettings& s) { s.tool_offset = v.as_vector(3); }},
    {"kp", [](const ConfigNode& v,
              PlannerSettings& s) { s.kp = v.as_vector(6, "", Range::non_negative()); }},
    {"kp_joint", [](const ConfigNode& v,
                    PlannerSettings& s) { s.kp_joint = v.as_number(Range::non_negative()); }},
    {"damping", [](const ConfigNode& v,
                   PlannerSettings& s) { s.damping = v.as_number(Range::non_negative()); }},
    {"null_space_gain",
     [](const ConfigNode& v, PlannerSettings& s) {
       s.null_space_gain = v.as_number(Range::non_negative());
     }},
    {"velocity_limit_fraction",
     [](const ConfigNode& v, PlannerSettings& s) {
       s.velocity_limit_fraction = v.as_number(Range::between(0.01, 1.0));
     }},
    {"joint_limit_margin",
     [](const ConfigNode& v, PlannerSettings& s) {
       s.joint_limit_margin = v.as_number(Range::between(0.0, 0.5));
     }},
    {"start_configuration",
     [](const ConfigNode& v, PlannerSettings& s) { s.start_configuration = v.as_vector(); }},
    {"approach_speed_fraction",
     [](const ConfigNode& v, PlannerSettings& s) {
       s.approach_speed_fraction = v.as_number(Range::between(0.01, 1.0));
     }},
    {"approach_tolerance",
     [](const ConfigNode& v, PlannerSettings& s) {
       s.approach_tolerance = v.as_number(Range::positive());
     }},
    {"goal_tolerance_position",
     [](const ConfigNode& v, PlannerSettings& s) {
       s.goal_tolerance_position = v.as_number(Range::positive());
     }},
    {"goal_tolerance_orientation",
     [](const ConfigNode& v, PlannerSettings& s) {
       s.goal_tolerance_orientation = v.as_number(Range::positive());
     }},
    {"rest_tolerance",
     [](const ConfigNode& v, PlannerSettings& s) {
       s.rest_tolerance = v.as_number(Range::positive());
     }},
    {"settle_time", [](const ConfigNode& v,
                       PlannerSettings& s) { s.settle_time = v.as_number(Range::non_negative()); }},
    {"timeout", [](const ConfigNode& v,
                   PlannerSettings& s) { s.timeout = v.as_number(Range::non_negative()); }},
    {"clearance_radius",
     [](const ConfigNode& v, PlannerSettings& s) {
       s.clearance_radius = v.as_number(Range::non_negative());
     }},
    {"obstacle_defaults",
     [](const ConfigNode& v, PlannerSettings& s) {
       s.obstacle_defaults = parse_obstacle_defaults(v);
     }},
    {"protocol",
     [](const ConfigNode& v, PlannerSettings& s) {
       s.protocol = v.as_choice<RobotProtocol>(
           {{"dmpfield", RobotProtocol::kDmpfield}, {"drake", RobotProtocol::kDrake}});
     }},
    {"arm_avoidance",
     [](const ConfigNode& v, PlannerSettings& s) { s.arm_avoidance = parse_arm_avoidance(v); }},
    {"status_timeout",
     [](const ConfigNode& v, PlannerSettings& s) {
       s.status_timeout = v.as_number(Range::between(1e-3, 10.0));
     }},
    {"reentry_distance",
     [](const ConfigNode& v, PlannerSettings& s) {
       s.reentry_distance = v.as_number(Range::non_negative());
     }},
    {"obstacle_bounds",
     [](const ConfigNode& v, PlannerSettings& s) { s.obstacle_bounds = parse_obstacle_bounds(v); }},
    {"goal_workspace",
     [](const ConfigNode& v, PlannerSettings& s) { s.goal_workspace = parse_workspace_box(v); }},
};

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

PlannerSettings parse_settings(const ConfigNode& section) {
  PlannerSettings s;
  s.urdf = data_dir() + "/robots/iiwa14.urdf";
  s.obstacle_defaults.position = FieldVector::Zero(3);
  s.obstacle_defaults.velocity = FieldVector::Zero(3);
  read_keys(section, kPlannerKeys, s);
  return s;
}

}  // namespace

PlannerConfig parse_planner_config(const ConfigNode& root) {
  root.reject_unknown_keys({"dmp", "demo", "obstacles", "planner"});
  PlannerConfig config;
  config.dmp = parse_dmp(root["dmp"]);
  config.demo = parse_demonstration(root["demo"]);
  config.planner = parse_settings(root["planner"]);
  config.chain = std::make_shared<const SerialChain>(load_chain(root["planner"], config.planner));
  const int dimensions = config.planner.mode == ControlMode::kJoint ? 0 : 3;
  if (config.planner.mode != ControlMode::kJoint && config.demo.dimensions() != 3) {
    root["demo"].fail_with(
        "planner.mode " +
        std::string(config.planner.mode == ControlMode::kPose ? "pose" : "position") +
        " needs a 3-D position demonstration (m, world frame), got " +
        std::to_string(config.demo.dimensions()) + " dimensions");
  }
  if (config.planner.mode == ControlMode::kPose && !config.demo.orientation) {
    root["demo"].fail_with(
        "planner.mode pose needs an orientation in the demonstration (start_orientation, "
        "goal_orientation)");
  }
  if (config.planner.mode == ControlMode::kJoint && root.has("obstacles") &&
      !root["obstacles"].elements().empty()) {
    root["obstacles"].fail_with("planner.mode joint: obstacles act on a Cartesian point");
  }
  config.obstacles = parse_obstacles(root["obstacles"], dimensions);
  check_configured_obstacles(root["obstacles"], config.obstacles, config.planner.obstacle_bounds,
                             "planner.obstacle_bounds");
  return config;
}

std::vector<std::string> planner_keys() { return key_names(kPlannerKeys); }

PlannerConfig load_planner_config(const std::string& path) {
  return parse_planner_config(ConfigNode::load(path));
}

PlannerDmp learn_planner_dmp(const PlannerConfig& config) {
  if (!config.chain) throw std::invalid_argument("PlannerConfig: no chain (not loaded)");
  return learn_planner_dmp(config.planner.mode, config.dmp.parameters, config.demo.position,
                           config.demo.orientation, config.dmp.time_scale,
                           config.chain->num_joints());
}

Planner make_planner(const PlannerConfig& config) {
  return Planner(config.planner, learn_planner_dmp(config), *config.chain, config.obstacles);
}

}  // namespace dmpfield
