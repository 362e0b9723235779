// SPDX-License-Identifier: BSD-3-Clause
// LCM channel names of the dmpfield nodes.
#pragma once

namespace dmpfield::nodes {

inline constexpr char kIiwaStatusChannel[] = "IIWA_STATUS";              // iiwa_status_t
inline constexpr char kIiwaCommandChannel[] = "IIWA_COMMAND";            // iiwa_command_t
inline constexpr char kObstaclesChannel[] = "OBSTACLES";                 // obstacles_t
inline constexpr char kPlannerStateChannel[] = "PLANNER_STATE";          // planner_state_t
inline constexpr char kPlannerGoalChannel[] = "PLANNER_GOAL";            // planner_goal_t
inline constexpr char kPlannerObstaclesChannel[] = "PLANNER_OBSTACLES";  // obstacles_t

}  // namespace dmpfield::nodes
