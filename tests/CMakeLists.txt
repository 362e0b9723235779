# SPDX-License-Identifier: BSD-3-Clause
find_package(cmocka REQUIRED)

# dmpfield_add_test(NAME SOURCE [RELEASE_ONLY] [SOURCES ...] [LIBS ...] [LABELS ...])
# SOURCE is relative to the project root (tests/<area>/file.cpp). Builds it (with the further
# files SOURCES, same convention; their cases reach SOURCE's main() through
# DMPFIELD_TEST_CASES, test_support.hpp) into test_NAME and registers every
# `cmocka_unit_test(case)` in them as the ctest test NAME.case, so ctest lists, runs and reports
# each case on its own. A case name the binary does not hold fails (test_support.hpp),
# so a case commented out of the binary's main stays registered and fails; after the link, the
# build fails when the binary holds a case that is not registered (check_cases.cmake).
# RELEASE_ONLY: a test of the library's numbers (DMP fits and rollouts, fields, kinematics, the
# planner's tick), built and run in the Release build only, not in the sanitizer build
# (DMPFIELD_SANITIZE). The library code it checks runs under ASan + UBSan in every node, fuzz and
# closed-loop test; what the sanitizer build keeps is what ASan finds: the decoders, the nodes'
# handlers, the ODE boundary, the config and CLI parsers (tests/README.md, "Order and sanitizers").
function(dmpfield_add_test name source)
  cmake_parse_arguments(ARG "RELEASE_ONLY" "" "SOURCES;LIBS;LABELS" ${ARGN})
  if(ARG_RELEASE_ONLY AND DMPFIELD_SANITIZE)
    return()
  endif()
  set(sources "")
  foreach(file ${source} ${ARG_SOURCES})
    get_filename_component(file ${file} ABSOLUTE BASE_DIR ${PROJECT_SOURCE_DIR})
    list(APPEND sources ${file})
  endforeach()
  add_executable(test_${name} ${sources})
  target_include_directories(test_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMOCKA_INCLUDE_DIR})
  target_link_libraries(test_${name} PRIVATE ${ARG_LIBS} ${CMOCKA_LIBRARIES} dmpfield_warnings)
  set_target_properties(test_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${sources})
  set(lines "")
  foreach(file ${sources})
    file(STRINGS ${file} file_lines REGEX "cmocka_unit_test\\(([a-z0-9_]+)\\)")
    list(APPEND lines ${file_lines})
  endforeach()
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  set(registered "")
  foreach(line ${lines})
    string(REGEX MATCHALL "cmocka_unit_test\\(([a-z0-9_]+)\\)" calls "${line}")
    foreach(call ${calls})
      string(REGEX REPLACE "cmocka_unit_test\\(([a-z0-9_]+)\\)" "\\1" case "${call}")
      add_test(NAME ${name}.${case} COMMAND test_${name} ${case})
      set_tests_properties(${name}.${case} PROPERTIES LABELS "${labels}"
                           ENVIRONMENT "DMPFIELD_ROOT=${PROJECT_SOURCE_DIR};DMPFIELD_BIN=${CMAKE_BINARY_DIR}/bin")
      string(APPEND registered ",${case}")
    endforeach()
  endforeach()
  add_custom_command(TARGET test_${name} POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:test_${name}> -DREGISTERED=${registered}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_cases.cmake
    VERBATIM)
endfunction()

# The test binaries' main(): an unknown case name fails, --list names the cases.
dmpfield_add_test(registration tests/registration_test.cpp)

# One fragment per area, each calling dmpfield_add_test for its files (each must exist).
# ctest's TIMEOUT of the tests that run processes (a backstop: the tests' own waits scale with
# $DMPFIELD_TEST_TIME_SCALE, tests/test_support.hpp), times 4 in the sanitizer build, as tools/test
# sets DMPFIELD_TEST_TIME_SCALE=4 for its stages: dmpfield_scaled_timeout(VAR SECONDS).
if(DMPFIELD_SANITIZE)
  set(dmpfield_timeout_scale 4)
else()
  set(dmpfield_timeout_scale 1)
endif()
function(dmpfield_scaled_timeout var seconds)
  math(EXPR scaled "${seconds} * ${dmpfield_timeout_scale}")
  set(${var} ${scaled} PARENT_SCOPE)
endfunction()
dmpfield_scaled_timeout(dmpfield_timeout_60 60)
dmpfield_scaled_timeout(dmpfield_timeout_180 180)
dmpfield_scaled_timeout(dmpfield_timeout_300 300)

foreach(area
    layering
    dmp
    coupling
    demo
    config
    rollout
    kinematics
    planner
    sim
    nodes
    bench
    plot
    integration
    drake
    messages
    view
    fuzz
    scenarios
    python
    launch
    teach
    docs)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${area}/tests.cmake)
endforeach()

# Every program: --help, a bogus argument, and the installed programs (cmake --install).
set(programs dmp-planner iiwa-sim dmp-monitor dmp-rollout obstacle-send goal-send iiwa-kin
    dmp-logger dmp-replay dmp-learn)
if(NOT DMPFIELD_SANITIZE)
  list(APPEND programs dmp-bench dmp-scenarios)  # the benchmarks: not built with the sanitizers
endif()
set(all_programs_built TRUE)
foreach(program ${programs})
  if(NOT TARGET ${program})
    set(all_programs_built FALSE)
  endif()
endforeach()
if(all_programs_built)
  dmpfield_add_test(programs tests/programs_test.cpp)
  target_compile_definitions(test_programs PRIVATE DMPFIELD_CMAKE_COMMAND="${CMAKE_COMMAND}"
                                                   DMPFIELD_WITH_BENCHMARKS=$<NOT:$<BOOL:${DMPFIELD_SANITIZE}>>)
  target_link_libraries(test_programs PRIVATE dmpfield)  # dmpfield/version.hpp
  add_dependencies(test_programs ${programs})
endif()

# The tests on the wall clock (labels realtime, browser) run alone even under ctest -j: what they see
# depends on the machine's speed, so they never share it with another test (tools/test runs the
# sanitizer build's integration stage two at a time).
get_property(all_tests DIRECTORY PROPERTY TESTS)
foreach(test ${all_tests})
  get_test_property(${test} LABELS labels)
  if("realtime" IN_LIST labels OR "browser" IN_LIST labels)
    set_tests_properties(${test} PROPERTIES RUN_SERIAL TRUE)
  endif()
endforeach()

# Every C/C++ file of the project follows .clang-format.
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT AND NOT DMPFIELD_SANITIZE)  # in the Release build only
  file(GLOB_RECURSE formatted_sources CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/include/*.hpp ${PROJECT_SOURCE_DIR}/src/*.hpp
       ${PROJECT_SOURCE_DIR}/src/*.cpp ${PROJECT_SOURCE_DIR}/tests/*.hpp
       ${PROJECT_SOURCE_DIR}/tests/*.cpp)
  add_test(NAME style.clang_format
           COMMAND ${CLANG_FORMAT} --dry-run -Werror ${formatted_sources})
  set_tests_properties(style.clang_format PROPERTIES LABELS "unit")
endif()
