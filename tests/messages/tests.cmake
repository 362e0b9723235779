# SPDX-License-Identifier: BSD-3-Clause
# The tools' reading of the LCM messages (tools/dmpfield_tools/messages.py), pytest with the
# .venv's Python, one ctest test per test function of tests/messages/test_messages.py:
#   messages.obstacle_solids: obstacle-send's box, capsule, plane and sphere, written to an LCM log
#                             (LCM's file:// provider), decoded in Python into their solids.
# Skipped (exit 77, tests/conftest.py) when the .venv is missing.
if(NOT TARGET dmpfield_lcmtypes_python OR NOT TARGET obstacle-send OR DMPFIELD_SANITIZE)
  return()  # pure Python but for obstacle-send: in the Release build only
endif()
foreach(case obstacle_solids)
  add_test(NAME messages.${case}
           COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_LIST_DIR}/test_messages.py::test_${case})
  set_tests_properties(messages.${case} PROPERTIES
    LABELS unit
    SKIP_RETURN_CODE 77
    TIMEOUT 120
    ENVIRONMENT "DMPFIELD_ROOT=${PROJECT_SOURCE_DIR};DMPFIELD_BIN=${CMAKE_BINARY_DIR}/bin;DMPFIELD_BUILD=${CMAKE_BINARY_DIR}")
endforeach()
