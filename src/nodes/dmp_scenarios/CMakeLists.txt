# SPDX-License-Identifier: BSD-3-Clause
# dmp-scenarios: the scenario benchmark of issue 17 (no LCM). The logic is a library so that the
# smoke test (tests/scenarios/) calls it in process; main.cpp only forwards the command line.
add_library(dmpfield_scenarios STATIC scenarios.cpp cli.cpp)
target_include_directories(dmpfield_scenarios PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(dmpfield_scenarios
  PUBLIC dmpfield
  PRIVATE dmpfield::planner_config dmpfield::config dmpfield_command_line dmpfield_warnings)

add_executable(dmp-scenarios main.cpp)
target_link_libraries(dmp-scenarios PRIVATE dmpfield_scenarios dmpfield_command_line dmpfield_warnings)
