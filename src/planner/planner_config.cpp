#include "dmpfield/planner/planner_config.hpp"

#include "dmpfield/config/obstacle_config.hpp"

namespace dmpfield {
namespace {

Obstacle parse_obstacle_defaults(const ConfigNode& section) {
  Obstacle defaults;
  defaults.position = FieldVector::Zero(3);
  defaults.velocity = FieldVector::Zero(3);
  if (!section.defined()) return defaults;
  section.reject_unknown_keys({"field", "lambda", "beta", "eta", "influence", "min_distance"});
  defaults.field =
      section.choice("field", FieldType::kDynamic,
                     {{"dynamic", FieldType::kDynamic}, {"static", FieldType::kStatic}});
  defaults.lambda = section.number("lambda", defaults.lambda, Range::non_negative());
  defaults.beta = section.number("beta", defaults.beta, Range::at_least(1.0));
  defaults.eta = section.number("eta", defaults.eta, Range::non_negative());
  defaults.min_distance = section.number("min_distance", defaults.min_distance, Range::positive());
  defaults.influence =
      section.number("influence", defaults.influence, Range::above(defaults.min_distance));
  section.checked([&] { defaults.validate(); });
  return defaults;
}

PlannerSettings parse_settings(const ConfigNode& section) {
  PlannerSettings s;
  section.reject_unknown_keys({"mode",
                               "start",
                               "rate",
                               "urdf",
                               "base_link",
                               "frame",
                               "tool_offset",
                               "kp",
                               "kp_joint",
                               "damping",
                               "null_space_gain",
                               "velocity_limit_fraction",
                               "joint_limit_margin",
                               "start_configuration",
                               "approach_speed_fraction",
                               "approach_tolerance",
                               "goal_tolerance_position",
                               "goal_tolerance_orientation",
                               "rest_tolerance",
                               "timeout",
                               "clearance_radius",
                               "obstacle_defaults",
                               "protocol"});
  s.mode = section.choice("mode", s.mode,
                          {{"pose", ControlMode::kPose},
                           {"position", ControlMode::kPosition},
                           {"joint", ControlMode::kJoint}});
  s.start = section.choice(
      "start", s.start, {{"approach", StartMode::kApproach}, {"measured", StartMode::kMeasured}});
  s.rate = section.number("rate", s.rate, Range::between(1.0, 10000.0));
  s.urdf = section.file_path("urdf", "robots/iiwa14.urdf");
  s.base_link = section.string("base_link", s.base_link);
  s.frame = section.string("frame", s.frame);
  if (section.has("tool_offset")) s.tool_offset = section.vector("tool_offset", 3);
  if (section.has("kp")) {
    s.kp = section["kp"].as_vector(6, "", Range::non_negative());
  }
  s.kp_joint = section.number("kp_joint", s.kp_joint, Range::non_negative());
  s.damping = section.number("damping", s.damping, Range::non_negative());
  s.null_space_gain = section.number("null_space_gain", s.null_space_gain, Range::non_negative());
  s.velocity_limit_fraction = section.number("velocity_limit_fraction", s.velocity_limit_fraction,
                                             Range::between(0.01, 1.0));
  s.joint_limit_margin =
      section.number("joint_limit_margin", s.joint_limit_margin, Range::between(0.0, 0.5));
  if (section.has("start_configuration")) {
    s.start_configuration = section.vector("start_configuration");
  }
  s.approach_speed_fraction = section.number("approach_speed_fraction", s.approach_speed_fraction,
                                             Range::between(0.01, 1.0));
  s.approach_tolerance =
      section.number("approach_tolerance", s.approach_tolerance, Range::positive());
  s.goal_tolerance_position =
      section.number("goal_tolerance_position", s.goal_tolerance_position, Range::positive());
  s.goal_tolerance_orientation =
      section.number("goal_tolerance_orientation", s.goal_tolerance_orientation, Range::positive());
  s.rest_tolerance = section.number("rest_tolerance", s.rest_tolerance, Range::positive());
  s.settle_time = section.number("settle_time", s.settle_time, Range::non_negative());
  s.timeout = section.number("timeout", s.timeout, Range::non_negative());
  s.clearance_radius =
      section.number("clearance_radius", s.clearance_radius, Range::non_negative());
  s.obstacle_defaults = parse_obstacle_defaults(section["obstacle_defaults"]);
  s.protocol =
      section.choice("protocol", s.protocol,
                     {{"dmpfield", RobotProtocol::kDmpfield}, {"drake", RobotProtocol::kDrake}});
  return s;
}

}  // namespace

PlannerConfig parse_planner_config(const ConfigNode& root) {
  root.reject_unknown_keys({"dmp", "demo", "obstacles", "planner"});
  PlannerConfig config;
  config.dmp = parse_dmp(root["dmp"]);
  config.demo = parse_demonstration(root["demo"]);
  config.planner = parse_settings(root["planner"]);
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
  return config;
}

PlannerConfig load_planner_config(const std::string& path) {
  return parse_planner_config(ConfigNode::load(path));
}

}  // namespace dmpfield
