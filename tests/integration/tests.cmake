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

dmpfield_add_test(monitor tests/integration/monitor_test.cpp LIBS dmpfield::dmp_monitor)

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
dmpfield_add_test(integration_hostile tests/integration/hostile_obstacles_test.cpp
                  LIBS dmpfield::nodes_common lcm dmpfield::kinematics LABELS integration)
dmpfield_add_test(integration_commander tests/integration/commander_test.cpp
                  LIBS dmpfield::nodes_common lcm dmpfield::kinematics LABELS integration)
dmpfield_add_test(integration_messages tests/integration/hostile_messages_test.cpp
                  LIBS dmpfield::nodes_common lcm dmpfield::kinematics LABELS integration)
dmpfield_add_test(integration_auth tests/integration/auth_test.cpp
                  LIBS dmpfield::nodes_common lcm dmpfield::kinematics LABELS integration)
foreach(name integration_launch integration_loop integration_faults integration_drake
             integration_arm integration_hostile integration_commander integration_messages
             integration_auth)
  add_dependencies(test_${name} ${integration_processes})
  set_target_properties(test_${name} PROPERTIES
                        CROSSCOMPILING_EMULATOR ${PROJECT_SOURCE_DIR}/tools/netns-run)
endforeach()
get_property(integration_tests DIRECTORY PROPERTY TESTS)
list(FILTER integration_tests INCLUDE REGEX "^integration_(launch|loop|faults|drake|arm|hostile|commander|messages|auth)\\.")
set_tests_properties(${integration_tests} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)
