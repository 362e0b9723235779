# SPDX-License-Identifier: BSD-3-Clause
# The planner's control tick (DMP + obstacle coupling + resolved-rate control) on in-memory
# settings, a learned DMP and a chain. No LCM, no YAML, no file reading: the configuration layer
# (dmpfield_planner_config, src/config/) reads the experiment and the URDF, the dmp-planner
# process wraps it.

# The planner's states, generated from lcmtypes/planner_state_t.lcm (lcmtypes/state_codes.cmake):
# a header-only target for the planner, the node and the monitor.
include(${PROJECT_SOURCE_DIR}/lcmtypes/state_codes.cmake)
dmpfield_generate_state_codes(${PROJECT_SOURCE_DIR}/lcmtypes/planner_state_t.lcm
                              ${PROJECT_BINARY_DIR}/generated/include/dmpfield/planner/planner_state.hpp)
add_library(dmpfield_planner_states INTERFACE)
target_include_directories(dmpfield_planner_states INTERFACE
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated/include>)
target_compile_features(dmpfield_planner_states INTERFACE cxx_std_17)

add_library(dmpfield_planner
  planner_dmp.cpp
  planner.cpp
  planner_task.cpp
  cartesian_task.cpp
  joint_task.cpp
  approach_profile.cpp
  arm_avoidance.cpp
)
add_library(dmpfield::planner ALIAS dmpfield_planner)
target_link_libraries(dmpfield_planner
  PUBLIC dmpfield dmpfield_kinematics dmpfield_planner_states
  PRIVATE dmpfield_warnings)
