# SPDX-License-Identifier: BSD-3-Clause
# dmp-planner: the fixed-rate DMP planner process over LCM. Its logic is the library
# dmpfield_planner_node (PlannerNode: handlers and tick on any lcm::LCM, memq:// in tests); the
# executable adds the process loops and the command line.
add_library(dmpfield_planner_node STATIC
  arm_link.cpp
  detour_worker.cpp
  drake_commander.cpp
  planner_node.cpp
  planner_node_goal.cpp
  planner_node_publish.cpp
  translators.cpp
  planner_loop.cpp)
add_library(dmpfield::planner_node ALIAS dmpfield_planner_node)
target_include_directories(dmpfield_planner_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(dmpfield_planner_node
  PUBLIC dmpfield_planner_config dmpfield::nodes_common
  PRIVATE dmpfield_warnings)

add_executable(dmp-planner main.cpp)
target_link_libraries(dmp-planner PRIVATE dmpfield_planner_node dmpfield_command_line dmpfield_warnings)
