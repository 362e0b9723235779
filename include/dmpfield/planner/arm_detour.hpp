// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The arm's detour: a collision-free joint path from a held arm to its goal pose, for the case
/// no local field resolves, a link held behind an obstacle while the DMP waits at its goal
/// (EQUATIONS.md, "The arm's detour"). Goal configurations come from the goal pose's self-motion
/// (the null space of the 6-D task, walked with inverse kinematics), the path from a
/// bidirectional rapidly-exploring random tree (RRT-Connect, Kuffner and LaValle 2000) whose
/// edges are certified by a clearance bound, shortened by random shortcuts. Deterministic: the
/// random numbers come from a fixed seed, the budget is a count of samples, never a time.
/// Allocates: runs off the control tick (the dmp-planner process's worker thread, or between the
/// ticks of a kinematic loop).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dmpfield/coupling/obstacle_field.hpp"
#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"

namespace dmpfield {

/// planner.arm_detour: the detour's settings (config/README.md).
struct ArmDetourSettings {
  bool enabled = false;  ///< plan a detour when the arm is held and the DMP waits at its goal
  /// m beyond the arm avoidance's safety distance that every configuration and every edge of the
  /// path keeps (certified), so that the velocity damper does not hold the arm on its way.
  double clearance = 0.002;
  int max_samples = 20000;      ///< RRT-Connect iterations before it gives up
  double step = 0.1;            ///< rad, the longest edge a tree grows by (joint-space norm)
  int shortcuts = 200;          ///< random shortcut attempts on the path found
  double speed_fraction = 0.8;  ///< peak joint speed along the path, share of the limits
  int attempts = 3;             ///< detours planned for one stall before it is only reported
  /// Throws std::invalid_argument naming the first bad setting, its value and its range.
  void validate() const;
};

/// What the planner asks for: the measured joints, the goal pose of the control frame and the
/// obstacles (true sizes, world frame). Filled by the Planner in preallocated storage.
struct DetourRequest {
  std::int64_t id = 0;  ///< increases with every request of one Planner
  Eigen::VectorXd q;    ///< rad, N: where the path starts
  /// Pose of the chain's tip frame at the goal (the control point's goal less the tool offset).
  Eigen::Isometry3d goal = Eigen::Isometry3d::Identity();
  std::vector<Obstacle> obstacles;  ///< capacity ObstacleSet::kCapacity, never reallocated
};

/// What the detour planner found.
struct DetourResult {
  std::int64_t id = 0;  ///< the request's
  bool found = false;
  /// rad, N each: from the request's q to a configuration of the goal pose; empty when not found.
  std::vector<Eigen::VectorXd> path;
  double clearance = 0.0;       ///< m, the smallest link clearance at the path's configurations
  int samples = 0;              ///< RRT-Connect iterations used
  int goal_configurations = 0;  ///< configurations of the goal pose that keep the clearance
  std::string reason;           ///< why not, when not found
};

/// The detour planner of one chain (the capsules of its moving links) and the arm avoidance's
/// safety distance. Construct once; plan() any number of times (not concurrently).
class ArmDetour {
 public:
  /// tool_offset: the control point in the tip frame (m); joint_limit_margin (rad): every
  /// configuration stays this far inside the limits. Allocates.
  ArmDetour(const SerialChain& chain, const ArmDetourSettings& settings, double safety_distance,
            const Eigen::Vector3d& tool_offset, double joint_limit_margin);

  /// The path for the request: its first entry the request's q, its last a configuration whose
  /// tip frame is at request.goal (inverse kinematics to 1e-7 m, 1e-6 rad). Every edge is
  /// certified by edge_clear: it keeps safety_distance + clearance from every obstacle, except on
  /// the held arm's way out (its retreat, and a first edge from the held q), where an edge keeps
  /// the clearance of the configuration it starts from less 2 mm when that is less. Allocates.
  DetourResult plan(const DetourRequest& request);

  /// m: the smallest surface distance of the moving links' capsules to the obstacles at q.
  double clearance(const Eigen::VectorXd& q, const std::vector<Obstacle>& obstacles);
  /// True when no link comes nearer than `floor` (m) anywhere on the segment from a to b: the
  /// clearance is evaluated at points spaced by the bound |d(q) - d(q')| <= sum_j R_j |q_j - q'_j|
  /// (R_j: the reach of the links beyond joint j from its axis).
  bool edge_clear(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double floor,
                  const std::vector<Obstacle>& obstacles);
  /// m per joint: R_j of the bound above.
  const Eigen::VectorXd& reach() const { return reach_; }

 private:
  bool within_margin(const Eigen::VectorXd& q) const;
  // The request's obstacles as shapes (shapes_), for clearance_at and edge_clear_at.
  void use_obstacles(const std::vector<Obstacle>& obstacles);
  double clearance_at(const Eigen::VectorXd& q);
  bool edge_clear_at(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double floor);
  // sum over link-obstacle pairs of max(0, reach - d)^2 at q (the request's shapes_).
  double crowding(const Eigen::VectorXd& q, double reach);
  double uniform(double lo, double hi);  // the next random number in [lo, hi)
  std::vector<Eigen::VectorXd> goal_configurations(const DetourRequest& request, double floor);

  const SerialChain& chain_;
  ArmDetourSettings settings_;
  double safety_distance_;
  Eigen::Vector3d tool_offset_;
  double margin_;
  ChainData data_;
  std::vector<LinkCapsule> moving_;  // the capsules some joint moves
  std::vector<Shape> shapes_;        // the request's obstacles
  Eigen::VectorXd reach_;
  std::uint64_t random_ = 0;  // the generator's state (splitmix64), reset by every plan()
};

}  // namespace dmpfield
