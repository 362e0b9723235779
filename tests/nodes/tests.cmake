# SPDX-License-Identifier: BSD-3-Clause
# The LCM nodes, one folder per node: common/ (message checks, the receiving path, the
# translators, the async log; no processes), planner/ (dmp-planner's node in process over
# memq://), sim/ (iiwa-sim's node: its allocation, Drake driver, command line, and the real process
# over UDP multicast LCM, label integration), obstacle_send/. The simulator core: tests/sim/.
#
# Integration tests: each ctest case runs its test binary inside a private network namespace
# through tools/netns-run (set as the target's CROSSCOMPILING_EMULATOR, which CMake puts in front
# of the test command). Inside, the test forks iiwa-sim ($DMPFIELD_BIN) and talks to it with LCM's
# default multicast URL, which the namespace routes to its own loopback. netns-run exits 77 when
# namespaces are unavailable, which ctest reports as skipped.
if(NOT TARGET dmpfield_nodes_common)
  return()
endif()

dmpfield_add_test(nodes_checks tests/nodes/common/message_checks_test.cpp LIBS dmpfield::nodes_common)
dmpfield_add_test(nodes_common tests/nodes/common/common_test.cpp
                  LIBS dmpfield::nodes_common dmpfield::sim_config dmpfield_command_line)
dmpfield_add_test(message_auth tests/nodes/common/message_auth_test.cpp LIBS dmpfield::nodes_common)

if(TARGET dmpfield_iiwa_sim)
  dmpfield_add_test(sim_alloc tests/nodes/sim/sim_allocation_test.cpp LIBS dmpfield::iiwa_sim)
  dmpfield_add_test(drake_protocol tests/nodes/sim/drake_protocol_test.cpp LIBS dmpfield::iiwa_sim)
endif()

if(TARGET dmpfield_obstacle_send)
  dmpfield_add_test(obstacle_send tests/nodes/obstacle_send/obstacle_send_test.cpp
                    LIBS dmpfield_obstacle_send lcm)
  add_dependencies(test_obstacle_send obstacle-send)
endif()

if(TARGET iiwa-sim)
  dmpfield_add_test(sim_cli tests/nodes/sim/sim_cli_test.cpp)
  add_dependencies(test_sim_cli iiwa-sim)

  dmpfield_add_test(sim_lcm tests/nodes/sim/sim_lcm_test.cpp
                    SOURCES tests/nodes/sim/sim_lcm_obstacles_test.cpp
                    LIBS dmpfield::nodes_common lcm dmpfield::kinematics LABELS integration)
  add_dependencies(test_sim_lcm iiwa-sim)
  set_target_properties(test_sim_lcm PROPERTIES
                        CROSSCOMPILING_EMULATOR ${PROJECT_SOURCE_DIR}/tools/netns-run)
  get_property(node_tests DIRECTORY PROPERTY TESTS)
  list(FILTER node_tests INCLUDE REGEX "^sim_lcm\\.")
  set_tests_properties(${node_tests} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT ${dmpfield_timeout_60})
  # iiwa-sim on the wall clock (the other cases use --lockstep): see tests/integration/tests.cmake.
  set_property(TEST sim_lcm.realtime_mode_publishes_status APPEND PROPERTY LABELS realtime)
endif()

# dmp-planner's node logic in process over memq:// (no network).
if(TARGET dmpfield_planner_node)
  dmpfield_add_test(planner_node tests/nodes/planner/planner_node_test.cpp
                    SOURCES tests/nodes/planner/planner_node_refusals_test.cpp LIBS dmpfield::planner_node)
  dmpfield_add_test(planner_drake tests/nodes/planner/planner_drake_test.cpp
                    LIBS dmpfield::planner_node)
  dmpfield_add_test(planner_node_faults tests/nodes/planner/planner_node_faults_test.cpp
                    LIBS dmpfield::planner_node)
  dmpfield_add_test(planner_node_auth tests/nodes/planner/planner_node_auth_test.cpp
                    LIBS dmpfield::planner_node)
endif()

# The nodes' translators and their receiving path, without a bus (both nodes' libraries).
if(TARGET dmpfield_planner_node AND TARGET dmpfield_iiwa_sim)
  dmpfield_add_test(node_translators tests/nodes/common/node_translators_test.cpp
                    LIBS dmpfield::planner_node dmpfield::iiwa_sim)
endif()

# AsyncLog (the loops' log and its writer thread), also under ThreadSanitizer. TSan cannot be
# combined with the ASan build, so the TSan binary exists only in the ordinary build.
dmpfield_add_test(async_log tests/nodes/common/async_log_test.cpp LIBS dmpfield::nodes_common)
if(NOT DMPFIELD_SANITIZE AND NOT DMPFIELD_FUZZ)
  add_executable(test_async_log_tsan ${PROJECT_SOURCE_DIR}/tests/nodes/common/async_log_test.cpp
                                     ${PROJECT_SOURCE_DIR}/src/nodes/common/async_log.cpp)
  target_include_directories(test_async_log_tsan PRIVATE ${PROJECT_SOURCE_DIR}/tests
                             ${PROJECT_SOURCE_DIR}/src/nodes ${CMOCKA_INCLUDE_DIR})
  target_compile_options(test_async_log_tsan PRIVATE -fsanitize=thread -g -O1)
  target_link_options(test_async_log_tsan PRIVATE -fsanitize=thread)
  find_package(Threads REQUIRED)
  target_link_libraries(test_async_log_tsan PRIVATE ${CMOCKA_LIBRARIES} Threads::Threads
                        dmpfield_warnings)
  set_target_properties(test_async_log_tsan PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                        ${CMAKE_BINARY_DIR}/tests)
  foreach(case every_line_is_written_whole_in_order_or_counted_dropped
               print_never_waits_for_a_stalled_reader)
    add_test(NAME async_log_tsan.${case} COMMAND test_async_log_tsan ${case})
    set_tests_properties(async_log_tsan.${case} PROPERTIES LABELS unit TIMEOUT 120
                         ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1:exitcode=66")
  endforeach()
endif()

# dmp-learn: logs written with lcm_eventlog in the test, learned, loaded by the planner's
# configuration; the noise case and the bad inputs.
if(TARGET dmpfield_learn)
  dmpfield_add_test(dmp_learn tests/nodes/dmp_learn_test.cpp
                    LIBS dmpfield_learn dmpfield::nodes_common lcm dmpfield::kinematics)
endif()
