// SPDX-License-Identifier: BSD-3-Clause
// The kinds of messages dmp-planner refuses, for its rejection log (common/log_rate.hpp): the
// first refusal of each kind from each sender is logged, later ones at the usual rate, and a
// summary line with the count of each kind every RejectionLog::kDefaultSummaryPeriod s of the
// planner's clock while anything was refused. Every kind but kStatusNotAfter counts in
// PLANNER_STATE.messages_rejected; kStatusNotAfter (a status not after the last one used) counts
// in statuses_ignored.
#pragma once

#include "common/message_auth.hpp"
#include "common/obstacle_messages.hpp"
#include "common/sender.hpp"

namespace dmpfield::planner_node {

enum PlannerRejection : int {
  kStatusInvalid = 0,   // does not decode, wrong joint count, non-finite values
  kStatusSecondSource,  // from a second sender while the followed simulator is live
  kStatusReplay,        // sequence not above the followed sender's last
  kStatusNoSender,      // sender_id 0 (these three in Rejections::reject_source's order)
  kStatusTimeJump,      // utime more than kMaxStatusJump after the last status used
  kStatusNotAfter,      // utime not after the last status used (ignored, statuses_ignored)
  kObstaclesFirst,      // + ObstacleRefusal: the OBSTACLES kinds, in ObstacleRefusal's order
  kGoalInvalid = kObstaclesFirst + static_cast<int>(nodes::ObstacleRefusal::kCount),
  kGoalReach,      // farther from the shoulder than the arm's reach
  kGoalWorkspace,  // outside planner.goal_workspace
  kGoalMode,       // the planner's mode takes no goal (joint mode)
  kAuthFirst,      // + auth_kind(AuthFault): a message that failed authentication or its sequence
  kRejectionKinds = kAuthFirst + nodes::kAuthKinds
};

// The kinds' names, in order (the summary's words).
inline const char* const kRejectionNames[kRejectionKinds] = {
    "invalid status",
    DMPFIELD_SOURCE_REFUSAL_NAMES("status"),
    "status utime jump",
    "status not after the last (ignored)",
    DMPFIELD_OBSTACLE_REFUSAL_NAMES,
    "invalid PLANNER_GOAL",
    "goal beyond the reach",
    "goal outside the workspace",
    "goal the mode does not take",
    DMPFIELD_AUTH_KIND_NAMES,
};

inline int obstacle_kind(nodes::ObstacleRefusal refusal) {
  return kObstaclesFirst + static_cast<int>(refusal);
}

}  // namespace dmpfield::planner_node
