// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The `rollout` section of a configuration: integration step, duration and the start and goal
/// overrides of spatial scaling (report 1.3; config/README.md's table is generated from
/// rollout_table()'s schema).
#pragma once

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dmpfield/config/config_node.hpp"
#include "dmpfield/config/demo_config.hpp"
#include "dmpfield/config/schema_doc.hpp"

namespace dmpfield {

struct RolloutConfig {
  double dt = 0.001;    // integration step (s), > 0
  double duration = 0;  // s, >= dt; default tau = time_scale * T
  // Overrides of the demonstration's start, goal and initial velocity (position part, D values).
  std::optional<Eigen::VectorXd> start;
  std::optional<Eigen::VectorXd> goal;
  std::optional<Eigen::VectorXd> start_velocity;
  // Overrides for the orientation part (unit quaternions [w, x, y, z]; rad/s, world frame).
  std::optional<Eigen::Quaterniond> start_orientation;
  std::optional<Eigen::Quaterniond> goal_orientation;
  std::optional<Eigen::Vector3d> start_angular_velocity;

  // round(duration / dt): the number of steps.
  long long steps() const;
};

// The most steps a rollout may take (1e7: 2.8 hours at 1 kHz).
inline constexpr double kMaxRolloutSteps = 1e7;

// Reads the `rollout` map (absent or null: every default). The position keys need a position part
// of demo with as many dimensions, the orientation keys an orientation part. time_scale is the
// dmp section's (for the default duration). Throws ConfigError.
RolloutConfig parse_rollout(const ConfigNode& section, const Demonstration& demo,
                            double time_scale);

// The table of the `rollout` keys (`dmp-rollout --print-schema rollout`).
TableDoc rollout_table();

}  // namespace dmpfield
