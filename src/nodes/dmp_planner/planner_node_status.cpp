// SPDX-License-Identifier: BSD-3-Clause
// PlannerNode: the arm's status, both protocols: checks, the one source followed, utimes
// (stale, reordered, jumping), and when the status is stale.
#include <cstdio>
#include <string>

#include "common/channels.hpp"
#include "common/drake_iiwa.hpp"
#include "common/log_rate.hpp"
#include "common/message_checks.hpp"
#include "dmp_planner/planner_node.hpp"
#include "dmp_planner/planner_node_impl.hpp"

namespace dmpfield::planner_node {
namespace {

// A gap in the status longer than this restarts the commanded position at the measured one.
constexpr double kDrakeStatusGap = 0.1;  // s

// A status whose utime is further than this after the last one's is refused (a clock that jumps
// ahead: the simulator's utime is its sim time and advances by one status period).
constexpr std::int64_t kMaxStatusJump = 1000000;  // us

}  // namespace

bool PlannerNode::second_source(double now) const {
  return second_source_time_ >= 0.0 && now - second_source_time_ <= status_timeout_;
}

bool PlannerNode::status_stale(double now) const {
  return have_status_ && now - last_status_time_ > status_timeout_;
}

void PlannerNode::handle_status(const void* data, int size, double now,
                                std::int64_t arrival_utime) {
  if (protocol_ == RobotProtocol::kDrake) {
    handle_drake_status(data, size, now);
    return;
  }
  const std::int64_t receipt = arrival_utime > 0 ? arrival_utime : nodes::unix_utime_now();
  const iiwa_status_t* status = status_in_.receive(data, size, receipt);
  if (status == nullptr) return;
  // The source is checked first and committed only once the status is used: a status refused
  // for its utime (a forgery with the simulator's id and a higher sequence) leaves the followed
  // sequence as it was.
  const nodes::SourceVerdict source =
      status_source_.check(status->sender_id, status->sequence, now);
  if (source != nodes::SourceVerdict::kAccepted) {
    if (source == nodes::SourceVerdict::kOtherSender) {
      if (!second_source(now)) {
        std::snprintf(second_source_reason_, sizeof(second_source_reason_),
                      "two sources of %s (ids %lld, %lld)", status_in_.channel(),
                      static_cast<long long>(status_source_.id()),
                      static_cast<long long>(status->sender_id));
        log_.print(stderr, "dmp-planner: %s: holding until only one is heard for %g s\n",
                   second_source_reason_, status_timeout_);
      }
      second_source_time_ = now;
    }
    status_in_.reject_source(kStatusSecondSource, source, status_source_);
    return;
  }
  // After a hold any utime is taken: the simulator may have restarted, its clock from 0.
  const bool holding = planner_.output().state == PlannerState::kHolding;
  if (have_status_ && !holding && status->utime > status_utime_ + kMaxStatusJump) {
    status_in_.reject(kStatusTimeJump, status->sender_id, [&] {
      return "utime " + std::to_string(status->utime) + " more than " +
             std::to_string(kMaxStatusJump / 1000000) + " s after the last status's " +
             std::to_string(status_utime_);
    });
    return;
  }
  // Older than (or as old as) the last status used: stale, reordered or duplicated.
  if (have_status_ && !holding && status->utime <= status_utime_) {
    status_in_.reject(kStatusNotAfter, status->sender_id, ignored_, [&] {
      return "utime " + std::to_string(status->utime) + " not after the last one's " +
             std::to_string(status_utime_);
    });
    return;
  }
  status_source_.commit(status->sender_id, status->sequence, now);
  for (int j = 0; j < n_; ++j) {
    q_[j] = status->joint_position_measured[j];
    dq_[j] = status->joint_velocity_estimated[j];
  }
  status_utime_ = status->utime;
  last_status_time_ = now;
  have_status_ = true;
  pending_status_ = true;
}

void PlannerNode::handle_drake_status(const void* data, int size, double now) {
  const ::drake::lcmt_iiwa_status* status = drake_status_in_.receive(data, size, 0);
  if (status == nullptr) return;
  const bool gap = now - last_status_time_ > kDrakeStatusGap;
  // Not after the last status used (reordered or duplicated): ignored, as with the dmpfield
  // protocol; after a gap any utime is taken (a restarted driver).
  if (have_status_ && !gap && status->utime <= status_utime_) {
    drake_status_in_.reject(kStatusNotAfter, 0, ignored_, [&] {
      return "utime " + std::to_string(status->utime) + " not after the last one's " +
             std::to_string(status_utime_);
    });
    return;
  }
  for (int j = 0; j < n_; ++j) {
    q_[j] = status->joint_position_measured[j];
    dq_[j] = status->joint_velocity_estimated[j];
  }
  if (!drake_commander_.started() || gap) {
    if (drake_commander_.started()) {
      log_.print(stderr,
                 "dmp-planner: no status for %.3f s: commanding from the measured pose again "
                 "(%lld times)\n",
                 now - last_status_time_, ++drake_restarts_);
    }
    drake_commander_.restart(q_);
  }
  status_utime_ = status->utime;
  last_status_time_ = now;
  have_status_ = true;
  pending_status_ = true;
}

}  // namespace dmpfield::planner_node
