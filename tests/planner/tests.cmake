# SPDX-License-Identifier: BSD-3-Clause
# The planner's control tick without processes: kinematic closed loops (perfect velocity
# tracking) on the iiwa model, limits, obstacles, allocation, configuration errors.
if(TARGET dmpfield_planner)
  dmpfield_add_test(planner tests/planner/planner_test.cpp RELEASE_ONLY
                    LIBS dmpfield_planner_config)
  dmpfield_add_test(planner_alloc tests/planner/planner_allocation_test.cpp RELEASE_ONLY
                    LIBS dmpfield_planner_config)
  dmpfield_add_test(planner_arm tests/planner/arm_avoidance_test.cpp RELEASE_ONLY
                    LIBS dmpfield_planner_config)
  dmpfield_add_test(planner_faults tests/planner/planner_faults_test.cpp RELEASE_ONLY
                    LIBS dmpfield_planner_config)
  dmpfield_add_test(planner_arm_shapes tests/planner/arm_shapes_test.cpp RELEASE_ONLY
                    LIBS dmpfield_planner_config)
  dmpfield_add_test(planner_broad tests/planner/broad_phase_test.cpp RELEASE_ONLY
                    LIBS dmpfield_planner_config)
  dmpfield_add_test(planner_stall tests/planner/planner_stall_test.cpp RELEASE_ONLY
                    LIBS dmpfield_planner_config)
  dmpfield_add_test(planner_rhythmic tests/planner/rhythmic_planner_test.cpp RELEASE_ONLY
                    LIBS dmpfield_planner_config)
  dmpfield_add_test(planner_phase tests/planner/phase_stopping_test.cpp RELEASE_ONLY
                    LIBS dmpfield_planner_config)
  dmpfield_add_test(planner_detour tests/planner/arm_detour_test.cpp RELEASE_ONLY
                    LIBS dmpfield_planner_config)
endif()
