#include "dmp_rollout/rollout_config.hpp"

#include <cmath>
#include <sstream>

namespace dmpfield {
namespace {

// The override under key, checked against the part of the demonstration it overrides.
void require_part(const ConfigNode& section, const char* key, bool present, const char* part) {
  if (section.has(key) && !present) {
    section[key].fail_with(std::string("the demonstration has no ") + part + " part to override");
  }
}

}  // namespace

long long RolloutConfig::steps() const { return std::llround(duration / dt); }

RolloutConfig parse_rollout(const ConfigNode& section, const Demonstration& demo,
                            double time_scale) {
  RolloutConfig config;
  config.duration = time_scale * demo.duration();
  if (!section.defined()) return config;
  section.reject_unknown_keys({"dt", "duration", "start", "goal", "start_velocity",
                               "start_orientation", "goal_orientation", "start_angular_velocity"});
  config.dt = section.number("dt", config.dt, Range::positive());
  config.duration = section.number("duration", config.duration, Range::at_least(config.dt));
  if (static_cast<double>(config.steps()) > kMaxRolloutSteps) {
    std::ostringstream expected;
    expected << "at most " << kMaxRolloutSteps << " steps of rollout.dt = " << config.dt << " s";
    section["duration"].fail(expected.str());
  }
  const int dims = demo.dimensions();
  for (const char* key : {"start", "goal", "start_velocity"}) {
    require_part(section, key, dims > 0, "position");
  }
  for (const char* key : {"start_orientation", "goal_orientation", "start_angular_velocity"}) {
    require_part(section, key, demo.orientation.has_value(), "orientation");
  }
  const std::string why = "the demonstration's dimensions";
  if (section.has("start")) config.start = section.vector("start", dims, why);
  if (section.has("goal")) config.goal = section.vector("goal", dims, why);
  if (section.has("start_velocity")) {
    config.start_velocity = section.vector("start_velocity", dims, why);
  }
  if (section.has("start_orientation")) {
    config.start_orientation = section.quaternion("start_orientation");
  }
  if (section.has("goal_orientation")) {
    config.goal_orientation = section.quaternion("goal_orientation");
  }
  if (section.has("start_angular_velocity")) {
    config.start_angular_velocity = section.vector("start_angular_velocity", 3);
  }
  return config;
}

}  // namespace dmpfield
