// SPDX-License-Identifier: BSD-3-Clause
// The kinds of messages iiwa-sim refuses, for its rejection log (common/log_rate.hpp): the first
// refusal of each kind from each sender is logged, later ones at the usual rate, and a summary
// line with the count of each kind every RejectionLog::kDefaultSummaryPeriod s of the
// simulator's clock (sim time in lockstep) while anything was refused. Command kinds count in
// IIWA_STATUS.commands_rejected, obstacle kinds in obstacles_rejected (each refused entry).
#pragma once

#include "common/message_auth.hpp"
#include "common/obstacle_messages.hpp"
#include "common/sender.hpp"

namespace dmpfield::sim {

enum SimRejection : int {
  kCommandInvalid = 0,  // does not decode, wrong joint count, non-finite values
  kCommandOtherSender,  // from another sender than the commander followed
  kCommandReplay,       // sequence not above the commander's last
  kCommandNoSender,     // sender_id 0
  kObstaclesFirst,      // + ObstacleRefusal: the OBSTACLES kinds, in ObstacleRefusal's order
  kAuthFirst = kObstaclesFirst + static_cast<int>(nodes::ObstacleRefusal::kCount),  // + auth_kind
  kSimRejectionKinds = kAuthFirst + nodes::kAuthKinds
};

inline const char* const kSimRejectionNames[kSimRejectionKinds] = {
    "invalid command",
    DMPFIELD_SOURCE_REFUSAL_NAMES("command"),
    DMPFIELD_OBSTACLE_REFUSAL_NAMES,
    DMPFIELD_AUTH_KIND_NAMES,
};

inline int obstacle_kind(nodes::ObstacleRefusal refusal) {
  return kObstaclesFirst + static_cast<int>(refusal);
}

}  // namespace dmpfield::sim
