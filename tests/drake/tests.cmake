# SPDX-License-Identifier: BSD-3-Clause
# Tests against Drake itself (tests/drake/test_drake.py, pytest with the .venv's Python; each test
# function is one ctest test, skipped with exit code 77 when the drake wheel is missing):
#   drake.fingerprints      (unit): the project's drake.lcmt_iiwa_* equal the classes of the wheel;
#   drake.sim_client        (integration): iiwa-sim --protocol drake driven with Drake's classes;
#   drake.drake_sim_client  (integration): tools/drake-sim driven by the same client.
# Integration cases run inside a private network namespace (tools/netns-run).
if(NOT TARGET drake_lcmtypes_python)
  return()
endif()
set(drake_test_python ${PROJECT_SOURCE_DIR}/.venv/bin/python)
set(drake_test_pytest -m pytest -q -s -p no:cacheprovider)
set(drake_test_script ${CMAKE_CURRENT_LIST_DIR}/test_drake.py)
set(drake_test_environment DMPFIELD_ROOT=${PROJECT_SOURCE_DIR} DMPFIELD_BIN=${CMAKE_BINARY_DIR}/bin
                           DMPFIELD_BUILD=${CMAKE_BINARY_DIR})
# In the sanitizer build only the case that runs a C++ program (sim_client: iiwa-sim); the pure
# Python cases run in the Release build (tests/CMakeLists.txt, RELEASE_ONLY).
set(drake_python_cases "")
set(drake_integration_cases "")
if(NOT DMPFIELD_SANITIZE)
  add_test(NAME drake.fingerprints
           COMMAND ${drake_test_python} ${drake_test_pytest} ${drake_test_script}::test_fingerprints)
  set_tests_properties(drake.fingerprints PROPERTIES LABELS unit)
  set(drake_python_cases fingerprints)
  set(drake_integration_cases drake_sim_client)
endif()
if(TARGET iiwa-sim)
  list(APPEND drake_integration_cases sim_client)
endif()
foreach(case ${drake_integration_cases})
  add_test(NAME drake.${case}
           COMMAND ${PROJECT_SOURCE_DIR}/tools/netns-run ${drake_test_python} ${drake_test_pytest}
                   ${drake_test_script}::test_${case})
  set_tests_properties(drake.${case} PROPERTIES LABELS integration TIMEOUT ${dmpfield_timeout_180})
endforeach()
# Registered in the Release build only: tools/test's stage 2 runs it (label release_integration).
if(TEST drake.drake_sim_client)
  set_property(TEST drake.drake_sim_client APPEND PROPERTY LABELS release_integration)
endif()
foreach(case ${drake_python_cases} ${drake_integration_cases})
  set_tests_properties(drake.${case} PROPERTIES
    SKIP_RETURN_CODE 77
    ENVIRONMENT "${drake_test_environment}")
endforeach()
