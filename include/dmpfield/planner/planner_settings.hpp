// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The DMP planner's settings: what the DMP describes, how it starts, the gains, limits and
/// tolerances of the control tick. Plain values, no file reading: the configuration layer
/// (dmpfield/config/planner_config.hpp) fills them from the `planner` section of an experiment
/// (config/README.md documents every key and its unit). What only the dmp-planner node uses (the
/// messages, the key, the bounds it holds messages to) is in PlannerNodeSettings of that layer.
#pragma once

#include <cmath>
#include <string>

#include <Eigen/Core>

#include "dmpfield/coupling/obstacle_field.hpp"
#include "dmpfield/planner/arm_avoidance.hpp"
#include "dmpfield/planner/arm_detour.hpp"

namespace dmpfield {

/// What the DMP describes and how its motion becomes joint velocities.
enum class ControlMode {
  kPose,      ///< 6-DOF DMP of the control point; Cartesian velocity control (report 2.9)
  kPosition,  ///< 3-D position DMP of the control point; orientation left to the null space
  kJoint,     ///< N-D joint-space DMP; q_dot = y_dot + kp_joint (y - q) (report 2.1.3)
};

/// How the planner starts the DMP once the arm's state is known.
enum class StartMode {
  kApproach,  ///< move in joint space to the start configuration, then run the demonstration
  kMeasured,  ///< run the DMP at once from the measured pose (spatial scaling of its start)
};

/// Phase stopping (Ijspeert et al. 2013; EQUATIONS.md, "Phase stopping"): while the measured
/// arm lags its DMP the DMP slows down by s = 1 + position_gain |p~ - p|^2 + orientation_gain
/// theta^2 (+ joint_gain |q - y|^2 in joint mode), p~ and p the measured and the DMP's control
/// point, theta the angle between the measured and the DMP's orientation. All 0: off (the DMP
/// steps exactly as without phase stopping).
struct PhaseStoppingSettings {
  double position_gain = 0.0;     ///< 1/m^2, on the control point's position error (>= 0)
  double orientation_gain = 0.0;  ///< 1/rad^2, on its orientation error, pose mode (>= 0)
  double joint_gain = 0.0;        ///< 1/rad^2, on |q - y|^2, joint mode (>= 0)
};

/// Every setting of the planner (config/README.md, `planner`). SI units; positions and
/// orientations in the world frame (the chain's base link); the control point is `tool_offset`
/// in `frame`. The Planner copies it at construction.
struct PlannerSettings {
  ControlMode mode = ControlMode::kPose;   ///< what the DMP describes
  StartMode start = StartMode::kApproach;  ///< how the motion starts
  double rate = 1000.0;                    ///< Hz, control ticks (the period is 1 / rate)
  /// Path of the arm's URDF (default: robots/iiwa14.urdf of the data folder, data_dir.hpp); read
  /// by the configuration layer, never by the Planner.
  std::string urdf;
  std::string base_link = "iiwa_link_0";  ///< the chain's base link: the world frame
  std::string frame = "iiwa_link_ee";     ///< control frame (the flange), the chain's tip
  Eigen::Vector3d tool_offset = Eigen::Vector3d::Zero();  ///< m, control point in `frame`
  /// 1/s, position (x, y, z) and orientation gains of the Cartesian tracking (report 2.9).
  Eigen::Matrix<double, 6, 1> kp =
      (Eigen::Matrix<double, 6, 1>() << 55, 55, 55, 44, 44, 44).finished();
  double kp_joint = 10.0;        ///< 1/s, joint-space tracking gain (joint mode and the approach)
  double damping = 0.02;         ///< damped pseudo-inverse (m, rad scale), >= 0
  double null_space_gain = 1.0;  ///< 1/s, joint-centring gain in the null space
  double velocity_limit_fraction = 0.95;  ///< commands scaled to this share of the limits
  double joint_limit_margin = 0.0175;     ///< rad: no command pushes closer to a limit
  /// rad (N, or empty): the IK seed of the DMP's start pose, solved at construction; empty: solved
  /// on the first tick, seeded by the measured q.
  Eigen::VectorXd start_configuration;
  double approach_speed_fraction = 0.25;     ///< of the velocity limits, peak of the approach
  double approach_tolerance = 2e-3;          ///< rad, |q - q_start|_inf to start the DMP
  double goal_tolerance_position = 2e-3;     ///< m, control point to the goal counted as reached
  double goal_tolerance_orientation = 1e-2;  ///< rad, angle to the goal counted as reached
  double rest_tolerance = 1e-2;              ///< rad/s, |q_dot|_inf counted as at rest
  double settle_time = 0.5;                  ///< s at the goal and at rest before done
  double timeout = 0.0;                      ///< s after the DMP start; 0: 3 tau + 10
  /// The stall check (dmp.stall_speed, dmp.stall_time, dmp.goal_tolerance; coupling/progress.hpp):
  /// NaN selects the defaults relative to the demonstration, 2 % of |g - y0| / tau, 0.1 tau and
  /// max(1 % of |g - y0|, goal_tolerance_position). m/s, s, m. Position and pose modes only.
  double stall_speed = NAN;
  double stall_time = NAN;
  double stall_goal_tolerance = NAN;
  double clearance_radius = 0.0;  ///< m added to every obstacle's radius in the field
  /// Field and gains for live obstacles (position, velocity and radius come with each one).
  Obstacle obstacle_defaults;
  ArmAvoidanceSettings arm_avoidance;  ///< whole-arm avoidance
  /// The detour of an arm held while its DMP waits at the goal (pose mode, arm avoidance on).
  ArmDetourSettings arm_detour;
  PhaseStoppingSettings phase_stopping;  ///< the DMP waits for an arm that lags it; off by default
  /// s without a valid status before holding (the KUKA's expiry); the node's clock decides.
  double status_timeout = 0.05;
  /// m (rad in joint mode): a first status with the control point this near the path, past its
  /// first 5 %, re-enters the DMP there instead of approaching.
  double reentry_distance = 0.25;
  /// Rhythmic DMPs (PlannerDmp::rhythmic): the cycles after which the planner stops the motion
  /// (Planner::stop(): the amplitude filtered to 0, the DMP converging to its anchor at rest,
  /// then kDone); 0: until stopped. Ignored by discrete DMPs.
  int cycles = 0;
};

}  // namespace dmpfield
