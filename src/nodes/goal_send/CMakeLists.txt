# SPDX-License-Identifier: BSD-3-Clause
# goal-send: publishes a new goal on PLANNER_GOAL from the command line.
add_executable(goal-send main.cpp)
target_link_libraries(goal-send PRIVATE dmpfield::nodes_common dmpfield_command_line dmpfield_warnings)
