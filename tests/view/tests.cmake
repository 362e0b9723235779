# SPDX-License-Identifier: BSD-3-Clause
# tools/view, tools/replay and playback with lcm-logplayer on recorded lockstep runs
# (tests/view/test_view.py, one ctest test per test function, run by pytest from .venv; label
# integration: real processes in private network namespaces) and in a real browser
# (tests/view/test_browser.py, pytest: Debian's chromium through Playwright; skipped with the reason when
# chromium or Playwright is missing). Exit code 77 means skipped.
if(NOT TARGET dmp-replay OR NOT TARGET dmpfield_lcmtypes_python)
  return()
endif()
set(view_environment DMPFIELD_ROOT=${PROJECT_SOURCE_DIR} DMPFIELD_BIN=${CMAKE_BINARY_DIR}/bin
                     DMPFIELD_BUILD=${CMAKE_BINARY_DIR})
# The sanitizer build runs the cases whose C++ programs read the log (keyed: dmp-replay --check of a
# signed log; logger: dmp-logger); the others check the Python viewer on a run the integration
# tests already make under the sanitizers.
set(view_cases keyed logger)
if(NOT DMPFIELD_SANITIZE)
  list(APPEND view_cases replay replay_moving logplayer html contacts)
endif()
foreach(case ${view_cases})
  add_test(NAME view.${case}
           COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python -m pytest -q -s -p no:cacheprovider
                   ${CMAKE_CURRENT_LIST_DIR}/test_view.py::test_${case})
  set_tests_properties(view.${case} PROPERTIES LABELS integration SKIP_RETURN_CODE 77
                       TIMEOUT ${dmpfield_timeout_300} ENVIRONMENT "${view_environment}")
endforeach()
# The cases only the Release build registers: tools/test's stage 2 runs them (label
# release_integration).
foreach(case replay replay_moving html contacts)
  if(TEST view.${case})
    set_property(TEST view.${case} APPEND PROPERTY LABELS release_integration)
  endif()
endforeach()
# The shapes cases read a synthetic log or frames (no processes): pure Python, in the Release
# build only.
if(NOT DMPFIELD_SANITIZE)
  foreach(case shapes shapes_change)
    add_test(NAME view.${case}
             COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python -m pytest -q -s -p no:cacheprovider
                     ${CMAKE_CURRENT_LIST_DIR}/test_view.py::test_${case})
    set_tests_properties(view.${case} PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 120
                         ENVIRONMENT "${view_environment}")
  endforeach()
endif()
# lcm-logplayer plays the log at its recorded speed (label realtime: tests/integration/tests.cmake).
if(TEST view.logplayer)
  set_property(TEST view.logplayer APPEND PROPERTY LABELS realtime)
endif()
# The browser cases check the viewer's JavaScript in chromium; the C++ processes they start run
# under the sanitizers in the other cases: in the Release build only (tests/CMakeLists.txt).
set(browser_cases live html playback shapes)
if(DMPFIELD_SANITIZE)
  set(browser_cases "")
endif()
foreach(case ${browser_cases})
  add_test(NAME view.browser_${case}
           COMMAND ${PROJECT_SOURCE_DIR}/tools/netns-run ${PROJECT_SOURCE_DIR}/.venv/bin/python
                   -m pytest -q -s -p no:cacheprovider
                   ${CMAKE_CURRENT_LIST_DIR}/test_browser.py::test_${case})
  set_tests_properties(view.browser_${case} PROPERTIES LABELS "integration;browser"
                       SKIP_RETURN_CODE 77 TIMEOUT ${dmpfield_timeout_300} ENVIRONMENT "${view_environment}")
endforeach()
