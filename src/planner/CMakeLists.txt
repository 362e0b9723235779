# The planner's control tick (DMP + obstacle coupling + resolved-rate control) and its
# configuration. No LCM: the dmp-planner process wraps it.
add_library(dmpfield_planner
  planner_config.cpp
  planner.cpp
  arm_avoidance.cpp
)
add_library(dmpfield::planner ALIAS dmpfield_planner)
target_link_libraries(dmpfield_planner
  PUBLIC dmpfield dmpfield_config dmpfield_kinematics
  PRIVATE dmpfield_warnings)
