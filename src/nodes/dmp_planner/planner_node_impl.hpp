// SPDX-License-Identifier: BSD-3-Clause
// Private to the PlannerNode sources (planner_node*.cpp): what they share besides the class
// (planner_node.hpp): the arm's reach for goals.
#pragma once

#include <cstdint>
#include <vector>

#include "dmp_planner/planner_node.hpp"

namespace dmpfield::planner_node {

// The arm's reach for goals (planner_node_goal.cpp).
GoalReach goal_reach(const SerialChain& chain);

}  // namespace dmpfield::planner_node
