// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/coupling/progress.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace dmpfield {
namespace {

void require_positive(double value, const char* member) {
  if (std::isfinite(value) && value > 0.0) return;
  char text[32];
  std::snprintf(text, sizeof(text), "%.17g", value);
  throw std::invalid_argument(std::string("ProgressSettings.") + member + " = " + text +
                              ", expected a finite value > 0");
}

}  // namespace

void ProgressSettings::validate() const {
  require_positive(stall_speed, "stall_speed");
  require_positive(stall_time, "stall_time");
  require_positive(goal_tolerance, "goal_tolerance");
}

const char* to_string(Outcome outcome) {
  switch (outcome) {
    case Outcome::kReached:
      return "reached";
    case Outcome::kStalled:
      return "stalled";
    case Outcome::kCollided:
      return "collided";
    case Outcome::kTimeout:
      return "timeout";
  }
  return "?";
}

ProgressMonitor::ProgressMonitor(const ProgressSettings& settings, int dimension)
    : settings_(settings) {
  settings_.validate();
  if (dimension < 1) {
    throw std::invalid_argument("ProgressMonitor dimension = " + std::to_string(dimension) +
                                ", expected >= 1");
  }
  anchor_ = Eigen::VectorXd::Zero(dimension);
  for (OutcomeReport* r : {&collision_, &stall_, &last_}) {
    r->position = Eigen::VectorXd::Zero(dimension);
  }
}

void ProgressMonitor::update(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
                             const Eigen::Ref<const Eigen::VectorXd>& goal,
                             const Obstacle* obstacles, int count) {
  updated_ = true;
  last_.outcome = Outcome::kTimeout;
  last_.goal_blocked = false;
  last_.time = t;
  last_.position = y;
  last_.goal_distance = (y - goal).norm();
  last_.obstacle = nearest_obstacle(obstacles, count, y);
  last_.clearance =
      last_.obstacle >= 0 ? surface_distance(obstacles[last_.obstacle], y) : kNoObstacle;
  if (!collided_ && last_.clearance < 0.0) {
    collided_ = true;
    collision_ = last_;
    collision_.outcome = Outcome::kCollided;
  }
  if (stalled_) return;
  const int blocking = nearest_obstacle(obstacles, count, goal);
  if (blocking >= 0 && surface_distance(obstacles[blocking], goal) < 0.0) {
    stalled_ = true;
    stall_ = last_;
    stall_.outcome = Outcome::kStalled;
    stall_.goal_blocked = true;
    stall_.obstacle = blocking;
    stall_.clearance = surface_distance(obstacles[blocking], goal);
    return;
  }
  const double radius = settings_.stall_speed * settings_.stall_time;
  if (slow_since_ < 0.0 || (y - anchor_).norm() > radius ||
      last_.goal_distance <= settings_.goal_tolerance) {
    slow_since_ = t;
    anchor_ = y;
    return;
  }
  if (t - slow_since_ >= settings_.stall_time) {
    stalled_ = true;
    stall_ = last_;
    stall_.outcome = Outcome::kStalled;
  }
}

OutcomeReport ProgressMonitor::report() const {
  if (collided_) return collision_;
  OutcomeReport out = last_;
  if (updated_ && last_.goal_distance <= settings_.goal_tolerance) {
    out.outcome = Outcome::kReached;
    return out;
  }
  if (stalled_) return stall_;
  out.outcome = Outcome::kTimeout;
  return out;
}

}  // namespace dmpfield
