#include "iiwa_sim/sim_config.hpp"

#include <filesystem>
#include <system_error>

#include "dmpfield/config/bounds_config.hpp"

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

}  // namespace

SimParameters default_sim_parameters() {
  SimParameters parameters;
  parameters.initial_q.resize(7);
  parameters.initial_q << -1.379052, -0.184313, 0.617667, -1.653402, -1.535101, -0.764581, 1.168875;
  return parameters;
}

SimConfig parse_sim_config(const ConfigNode& root, const std::string& repo_root) {
  root.reject_unknown_keys({"urdf", "base_link", "tip_link", "initial_q", "physics_rate",
                            "status_every_n_steps", "watchdog_timeout", "lockstep_timeout",
                            "collision_response", "contact_friction", "contact_stiffness",
                            "contact_damping", "stepper", "obstacle_bounds"});
  SimConfig config;
  config.source = root.source();
  config.urdf = find_urdf(root, repo_root);
  config.base_link = root.string("base_link", config.base_link);
  config.tip_link = root.string("tip_link", config.tip_link);
  SimParameters& physics = config.physics;
  if (root.has("initial_q")) physics.initial_q = root.vector("initial_q");
  config.physics_rate =
      root.number("physics_rate", config.physics_rate, Range::between(10.0, 100000.0));
  physics.dt = 1.0 / config.physics_rate;
  config.status_every_n_steps =
      root.integer("status_every_n_steps", config.status_every_n_steps, Range::between(1, 1000000));
  physics.watchdog_timeout =
      root.number("watchdog_timeout", physics.watchdog_timeout, Range::between(1e-4, 60.0));
  config.lockstep_timeout =
      root.number("lockstep_timeout", config.lockstep_timeout, Range::between(1e-3, 3600.0));
  physics.collision_response = root.boolean("collision_response", physics.collision_response);
  physics.contact_friction =
      root.number("contact_friction", physics.contact_friction, Range::between(0.0, 100.0));
  physics.contact_stiffness =
      root.number("contact_stiffness", physics.contact_stiffness, Range::between(1.0, 1e9));
  physics.contact_damping =
      root.number("contact_damping", physics.contact_damping, Range::between(0.0, 1e9));
  physics.stepper = root.choice("stepper", physics.stepper,
                                {{"step", Stepper::kStep}, {"quickstep", Stepper::kQuickStep}});
  config.obstacle_bounds = parse_obstacle_bounds(root["obstacle_bounds"]);
  return config;
}

SimConfig load_sim_config(const std::string& path, const std::string& repo_root) {
  return parse_sim_config(ConfigNode::load(path), repo_root);
}

}  // namespace dmpfield::sim
