# SPDX-License-Identifier: BSD-3-Clause
# The closed loop as real processes: dmp-monitor's statistics in-process (label unit), then
# tools/launch, dmp-planner, iiwa-sim, obstacle-send and dmp-monitor over UDP multicast LCM
# (label integration).
#
# Integration tests: each ctest case runs its test binary inside a private network namespace
# through tools/netns-run (the target's CROSSCOMPILING_EMULATOR, which CMake puts in front of the
# test command), so that the processes of one case talk over that namespace's loopback and
# nothing else hears them. netns-run exits 77 when namespaces are unavailable: ctest reports the
# case as skipped. The binaries come from $DMPFIELD_BIN (this build's bin/).
if(NOT TARGET dmpfield_dmp_monitor)
  return()
endif()

# The JSON the programs print is read with nlohmann-json (tests/integration/json.hpp; Debian's
# nlohmann-json3-dev, header only), in the tests alone.
find_package(nlohmann_json 3.11.2 REQUIRED)
dmpfield_add_test(monitor tests/integration/monitor_test.cpp
                  LIBS dmpfield::dmp_monitor nlohmann_json::nlohmann_json)

set(integration_processes iiwa-sim dmp-planner obstacle-send goal-send dmp-monitor)
foreach(process ${integration_processes})
  if(NOT TARGET ${process})
    return()
  endif()
endforeach()

dmpfield_add_test(integration_launch tests/integration/launch_test.cpp LABELS integration)
dmpfield_add_test(integration_loop tests/integration/closed_loop_test.cpp
                  LIBS dmpfield::nodes_common lcm dmpfield::kinematics LABELS integration)
dmpfield_add_test(integration_faults tests/integration/faults_test.cpp
                  LIBS dmpfield::nodes_common lcm dmpfield::kinematics LABELS integration)
dmpfield_add_test(integration_drake tests/integration/drake_loop_test.cpp
                  SOURCES tests/integration/drake_bus_test.cpp
                  LIBS dmpfield::nodes_common lcm dmpfield::kinematics LABELS integration)
dmpfield_add_test(integration_arm tests/integration/arm_avoidance_test.cpp
                  LIBS dmpfield::nodes_common lcm dmpfield::kinematics LABELS integration)
dmpfield_add_test(integration_hostile tests/integration/hostile_obstacles_test.cpp SOURCES tests/integration/stall_test.cpp
                  LIBS dmpfield::nodes_common lcm dmpfield::kinematics LABELS integration)
dmpfield_add_test(integration_commander tests/integration/commander_test.cpp
                  LIBS dmpfield::nodes_common lcm dmpfield::kinematics LABELS integration)
dmpfield_add_test(integration_messages tests/integration/hostile_messages_test.cpp
                  LIBS dmpfield::nodes_common lcm dmpfield::kinematics LABELS integration)
dmpfield_add_test(integration_auth tests/integration/auth_test.cpp
                  LIBS dmpfield::nodes_common lcm dmpfield::kinematics LABELS integration)
# Obstacles of real shape (issue 18): a box at the elbow, a capsule crossing, the workcell.
dmpfield_add_test(integration_shapes tests/integration/shapes_test.cpp
                  LIBS dmpfield::nodes_common lcm dmpfield::kinematics LABELS integration)
# The rhythmic task's amplitude and stop over PLANNER_GOAL (goal-send --amplitude, --stop), and
# the wiping's cycles round the bottle (iiwa_wiping.yaml) and after the crossing
# (iiwa_wiping_crossing.yaml).
dmpfield_add_test(integration_rhythmic tests/integration/rhythmic_bus_test.cpp
                  LIBS dmpfield::nodes_common lcm dmpfield::kinematics LABELS integration)
add_dependencies(test_integration_rhythmic dmp-logger)
foreach(name integration_launch integration_loop integration_faults integration_drake
             integration_arm integration_hostile integration_commander integration_messages
             integration_auth integration_shapes
             integration_rhythmic)
  add_dependencies(test_${name} ${integration_processes})
  target_link_libraries(test_${name} PRIVATE nlohmann_json::nlohmann_json)
  set_target_properties(test_${name} PROPERTIES
                        CROSSCOMPILING_EMULATOR ${PROJECT_SOURCE_DIR}/tools/netns-run)
  # The harness is compiled at -O1: the code under test runs in the processes it starts, built as
  # the build says. (Not without the sanitizers in their build: Eigen allocates differently under
  # ASan, so a plain harness frees what the instrumented libraries allocated with another scheme.)
  target_compile_options(test_${name} PRIVATE -O1)
endforeach()
get_property(integration_tests DIRECTORY PROPERTY TESTS)
list(FILTER integration_tests INCLUDE REGEX "^integration_(launch|loop|faults|drake|arm|hostile|commander|messages|auth|shapes|rhythmic)\\.")
set_tests_properties(${integration_tests} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT ${dmpfield_timeout_180})
# 34 s of simulated time in lockstep (its own tools/launch --timeout of 150 s, scaled).
set_tests_properties(integration_launch.lockstep_iiwa_wiping PROPERTIES
                     TIMEOUT ${dmpfield_timeout_300})
set_tests_properties(integration_rhythmic.round_the_bottle_every_cycle_repeats_within_1_mm
                     integration_rhythmic.the_bus_changes_the_amplitude_and_stops_at_the_anchor
                     integration_rhythmic.after_the_crossing_the_cycles_repeat_within_1_mm
                     PROPERTIES TIMEOUT ${dmpfield_timeout_300})
# Label realtime: the processes run on the wall clock (no --lockstep), so what the test sees depends
# on the build's speed. tools/test runs these in the Release build as well as in the sanitizer
# build (every other integration test runs once, in the sanitizer build).
set_property(TEST integration_launch.realtime_iiwa_6dof_obstacle
                  integration_faults.simulator_killed_and_restarted_realtime
                  integration_arm.crossing_obstacle_passes_without_contact
                  integration_drake.drake_planner_rejects_dmpfield_status
                  integration_drake.dmpfield_planner_rejects_drake_status
             APPEND PROPERTY LABELS realtime)
# The closed loops once more, authenticated: the lockstep and real-time runs of launch_test.cpp
# with DMPFIELD_TEST_KEYED=1 (tools/launch --key with a fresh key file), as
# integration_launch_keyed.<case>. The sanitizer build runs one lockstep and the real-time case:
# the signing and checking code is the same in every experiment.
set(keyed_cases lockstep_iiwa_6dof_obstacle)
if(NOT DMPFIELD_SANITIZE)
  list(APPEND keyed_cases lockstep_iiwa_6dof lockstep_iiwa_cartesian lockstep_iiwa_joint_space
       lockstep_iiwa_obstacle_3d lockstep_iiwa_elbow_obstacle lockstep_iiwa_link_in_the_way
       realtime_iiwa_6dof_obstacle)
endif()
foreach(case ${keyed_cases})
  add_test(NAME integration_launch_keyed.${case} COMMAND test_integration_launch ${case})
  set_tests_properties(integration_launch_keyed.${case} PROPERTIES
      LABELS integration SKIP_RETURN_CODE 77 TIMEOUT ${dmpfield_timeout_180}
      ENVIRONMENT "DMPFIELD_ROOT=${PROJECT_SOURCE_DIR};DMPFIELD_BIN=${CMAKE_BINARY_DIR}/bin;DMPFIELD_TEST_KEYED=1")
endforeach()
if(NOT DMPFIELD_SANITIZE)
  set_property(TEST integration_launch_keyed.realtime_iiwa_6dof_obstacle APPEND PROPERTY LABELS
               realtime)
  # The lockstep keyed runs only the Release build registers: tools/test's stage 2 runs them
  # (label release_integration).
  foreach(case ${keyed_cases})
    if(case MATCHES "^lockstep_" AND NOT case STREQUAL "lockstep_iiwa_6dof_obstacle")
      set_property(TEST integration_launch_keyed.${case} APPEND PROPERTY LABELS
                   release_integration)
    endif()
  endforeach()
else()
  # Real-time runs that repeat what a lockstep run checks under the sanitizers (the simulator
  # killed and restarted, the moving obstacle), each the length of its motion on the wall clock:
  # the Release build runs them; the sanitizer build keeps the real-time launch and the Drake
  # cross-protocol checks. ctest lists them as not run (disabled).
  set_tests_properties(integration_faults.simulator_killed_and_restarted_realtime
                       integration_arm.crossing_obstacle_passes_without_contact
                       PROPERTIES DISABLED TRUE)
endif()
