# SPDX-License-Identifier: BSD-3-Clause
# One folder per process; each folder's CMakeLists.txt finds what it needs (LCM, ODE, urdfdom).
# The command-line parser and the programs without LCM (iiwa-kin, dmp-rollout) are always
# built; the LCM message types and the LCM processes only with DMPFIELD_BUILD_NODES, tested here
# and nowhere else.

# The command-line parser of every program (iiwa-kin, dmp-bench too): no LCM dependency. Its
# users get --version too (common/program_version.hpp, the generated dmpfield/version.hpp).
add_library(dmpfield_command_line STATIC common/command_line.cpp)
target_include_directories(dmpfield_command_line PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dmpfield_command_line PUBLIC dmpfield_version PRIVATE dmpfield_warnings)

add_subdirectory(iiwa_kin)
add_subdirectory(dmp_rollout)
if(TARGET dmpfield_planner_config AND NOT DMPFIELD_SANITIZE)  # a benchmark: Release build only
  add_subdirectory(dmp_scenarios)
endif()
if(NOT DMPFIELD_BUILD_NODES)
  return()
endif()

add_subdirectory(${PROJECT_SOURCE_DIR}/lcmtypes ${PROJECT_BINARY_DIR}/lcmtypes)
add_subdirectory(common)
add_subdirectory(iiwa_sim)
add_subdirectory(dmp_planner)
add_subdirectory(obstacle_send)
add_subdirectory(goal_send)
add_subdirectory(dmp_monitor)
add_subdirectory(dmp_replay)
add_subdirectory(dmp_logger)
add_subdirectory(dmp_learn)
