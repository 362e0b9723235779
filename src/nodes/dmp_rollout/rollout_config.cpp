// SPDX-License-Identifier: BSD-3-Clause
#include "dmp_rollout/rollout_config.hpp"

#include <cmath>
#include <sstream>

#include "dmpfield/config/schema.hpp"

namespace dmpfield {
namespace {

// The rollout section with what its keys need of the demonstration.
struct RolloutKeys {
  RolloutConfig config;
  bool position = false;     // the demonstration has a position part
  bool orientation = false;  // and an orientation part
};

bool has_position(const RolloutKeys& k) { return k.position; }
bool has_orientation(const RolloutKeys& k) { return k.orientation; }

Schema<RolloutKeys> make_rollout_schema() {
  using C = RolloutConfig;
  const auto c = [](auto member) { return field(&RolloutKeys::config, member); };
  const char* no_position = "the demonstration has no position part to override";
  const char* no_orientation = "the demonstration has no orientation part to override";
  Schema<RolloutKeys> s("rollout");
  s.number("dt", c(&C::dt), "s", Range::positive(),
           "integration step; the coupling is held over a step");
  s.number("duration", c(&C::duration), "s", Range::any(),
           "length of the rollout; round(duration/dt) steps")
      .bound([](const RolloutKeys& k) { return Range::at_least(k.config.dt); },
             ">= `dt`, at most 1e7 steps")
      .absent("tau = time_scale × T", "1.5");
  s.list("start", c(&C::start), ListSize::named("D"), "position", Range::any(),
         "a new start (spatial scaling, report 1.3)")
      .absent("the demonstration's y(0)", "[0.5, 0, 0.45]")
      .needs(has_position, no_position);
  s.list("goal", c(&C::goal), ListSize::named("D"), "position", Range::any(), "a new goal")
      .absent("the demonstration's y(T)", "[0.45, 0.1, 0.55]")
      .needs(has_position, no_position);
  s.list("start_velocity", c(&C::start_velocity), ListSize::named("D"), "position/s", Range::any(),
         "initial velocity (physical); the default follows the demonstration's path at any "
         "`time_scale`")
      .absent("the demonstration's dy/dt(0) / time_scale", "[0, 0, 0.1]")
      .needs(has_position, no_position);
  s.quaternion("start_orientation", c(&C::start_orientation), "a new start orientation")
      .absent("the demonstration's q(0)", "[0, 1, 0, 0]")
      .needs(has_orientation, no_orientation);
  s.quaternion("goal_orientation", c(&C::goal_orientation), "a new goal orientation")
      .absent("the demonstration's q(T)", "[0, 0, 1, 0]")
      .needs(has_orientation, no_orientation);
  s.list("start_angular_velocity", c(&C::start_angular_velocity), ListSize::of(3),
         "rad/s, world frame", Range::any(), "initial angular velocity (physical)")
      .absent("the demonstration's omega(0) / time_scale", "[0, 0, 0.2]")
      .needs(has_orientation, no_orientation);
  s.validate([](const ConfigNode& section, RolloutKeys& k) {
    if (static_cast<double>(k.config.steps()) > kMaxRolloutSteps) {
      std::ostringstream expected;
      expected << "at most " << kMaxRolloutSteps << " steps of rollout.dt = " << k.config.dt
               << " s";
      section["duration"].fail(expected.str());
    }
  });
  return s;
}

const Schema<RolloutKeys>& rollout_schema() {
  static const Schema<RolloutKeys> schema = make_rollout_schema();
  return schema;
}

}  // namespace

long long RolloutConfig::steps() const { return std::llround(duration / dt); }

RolloutConfig parse_rollout(const ConfigNode& section, const Demonstration& demo,
                            double time_scale) {
  RolloutKeys keys;
  keys.config.duration = time_scale * demo.duration();
  keys.position = demo.dimensions() > 0;
  keys.orientation = demo.orientation.has_value();
  rollout_schema().read(section, keys,
                        ListSizes("D", demo.dimensions(), "the demonstration's dimensions"));
  return keys.config;
}

TableDoc rollout_table() { return rollout_schema().doc("rollout"); }

}  // namespace dmpfield
