// SPDX-License-Identifier: BSD-3-Clause
// PlannerNode: what it publishes besides the command of a tick (PLANNER_STATE,
// PLANNER_OBSTACLES: StateOutbox) and the progress lines of the log (Progress).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/channels.hpp"
#include "dmp_planner/planner_node.hpp"

namespace dmpfield::planner_node {

StateOutbox::StateOutbox(const Planner& planner) {
  state_.fault.reserve(256);
  state_.num_links = planner.chain().num_frames();
  state_.link_clearance.assign(state_.num_links, kNoObstacle);
  state_buffer_.resize(4096);
  obstacles_.num_obstacles = ObstacleSet::kCapacity;
  obstacles_.obstacles.assign(ObstacleSet::kCapacity, obstacle_t{});
  obstacles_buffer_.resize(obstacles_.getEncodedSize());
}

void StateOutbox::publish_state(nodes::Publisher& bus, const PlannerOutput& out,
                                std::int64_t status_utime, double compute, double period_error,
                                const StateCounts& counts) {
  to_planner_state(out, status_utime, compute, period_error, counts, state_);
  bus.publish(nodes::kPlannerStateChannel, state_, state_buffer_);
}

void StateOutbox::publish_obstacles(nodes::Publisher& bus, const Planner& planner,
                                    std::int64_t unix_utime) {
  to_planner_obstacles(planner.obstacles(), planner.clock(), unix_utime, obstacles_);
  bus.publish(nodes::kPlannerObstaclesChannel, obstacles_, obstacles_buffer_);
}

void Progress::note(double compute, double period_error) {
  worst_period_error_ = std::max(worst_period_error_, std::fabs(period_error));
  worst_compute_ = std::max(worst_compute_, compute);
}

bool Progress::state_changed(PlannerState state, PlannerState* previous) {
  if (state == last_state_) return false;
  *previous = last_state_;
  last_state_ = state;
  return true;
}

bool Progress::line_due(double clock) {
  const auto second = static_cast<long long>(std::floor(clock));
  if (second <= last_second_) return false;
  last_second_ = second;
  return true;
}

void Progress::reset_worst() {
  worst_period_error_ = 0.0;
  worst_compute_ = 0.0;
}

void PlannerNode::report(const PlannerOutput& out, double compute, double period_error) {
  progress_.note(compute, period_error);
  PlannerState previous;
  if (progress_.state_changed(out.state, &previous)) {
    if (out.state == PlannerState::kDone) {
      // The run's result, at the tick it is done (what follows is the arm at rest until stopped).
      log_.print(stdout,
                 "dmp-planner: t = %.3f s: %s -> done (goal %.9g m %.9g rad, %lld commands)\n",
                 planner_.clock(), to_string(previous), out.goal_position_error,
                 out.goal_orientation_error, counts_.commands_sent);
    } else {
      log_.print(stdout, "dmp-planner: t = %.3f s: %s -> %s%s%s\n", planner_.clock(),
                 to_string(previous), to_string(out.state), out.fault[0] != '\0' ? ": " : "",
                 out.fault);
    }
  }
  if (!progress_.line_due(planner_.clock())) return;
  log_.print(stdout,
             "dmp-planner: t = %.1f s %s phase %.3f, goal %.4f m %.4f rad, clearance %.3f m, "
             "arm %.3f m (link %d)%s%s, tick %.1f us (max %.1f), |period error| max %.1f us, "
             "overruns %lld\n",
             planner_.clock(), to_string(out.state), out.phase, out.goal_position_error,
             out.goal_orientation_error, out.min_clearance, out.arm_clearance, out.closest_link,
             out.safety_override ? ", safety override" : "", out.detour ? ", on its detour" : "",
             compute * 1e6, progress_.worst_compute() * 1e6, progress_.worst_period_error() * 1e6,
             counts_.overruns);
  progress_.reset_worst();
  goals_.log_latest(planner_);
  if (rejections_.kinds().summary_due(planner_.clock())) {
    char counts[768];
    log_.print(stderr,
               "dmp-planner: t = %.1f s: rejected so far: %s (%lld messages rejected, %lld "
               "statuses ignored)\n",
               planner_.clock(), rejections_.kinds().summary(counts, sizeof(counts)),
               refusals_.rejected.value, refusals_.ignored.value);
  }
}

void PlannerNode::publish_state(double compute, double period_error) {
  const StateCounts counts{counts_.overruns, counts_.commands_sent, refusals_.rejected.value,
                           refusals_.ignored.value};
  outbox_.publish_state(bus_, planner_.output(), feed_.utime(), compute, period_error, counts);
}

void PlannerNode::publish_obstacles(std::int64_t unix_utime) {
  outbox_.publish_obstacles(bus_, planner_, unix_utime);
}

}  // namespace dmpfield::planner_node
