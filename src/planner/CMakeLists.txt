# SPDX-License-Identifier: BSD-3-Clause
# The planner's control tick (DMP + obstacle coupling + resolved-rate control) on in-memory
# settings, a learned DMP and a chain. No LCM, no YAML, no file reading: the configuration layer
# (dmpfield_planner_config, src/config/) reads the experiment and the URDF, the dmp-planner
# process wraps it.

add_library(dmpfield_planner
  planner_dmp.cpp
  planner.cpp
  planner_task.cpp
  cartesian_task.cpp
  joint_task.cpp
  rhythmic_task.cpp
  approach_profile.cpp
  arm_avoidance.cpp
  arm_detour.cpp
)
add_library(dmpfield::planner ALIAS dmpfield_planner)
target_link_libraries(dmpfield_planner
  PUBLIC dmpfield dmpfield_kinematics
  PRIVATE dmpfield_warnings)
