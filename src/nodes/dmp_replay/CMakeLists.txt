# SPDX-License-Identifier: BSD-3-Clause
# dmp-replay (tools/replay): re-runs the planner node on a recorded LCM log, in process, with no
# network, and compares its commands with the recorded ones; also prints a configuration's
# demonstrated flange path for tools/view.
add_library(dmpfield_replay STATIC replay.cpp)
target_include_directories(dmpfield_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(dmpfield_replay
  PUBLIC dmpfield_planner_config
  PRIVATE dmpfield_planner_node dmpfield_warnings)

add_executable(dmp-replay main.cpp)
target_link_libraries(dmp-replay PRIVATE dmpfield_replay dmpfield_command_line dmpfield_warnings)
