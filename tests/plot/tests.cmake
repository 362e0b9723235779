# SPDX-License-Identifier: BSD-3-Clause
# tools/plot, the Python plotting tool (dmpfield_tools.plot, run with the .venv's Python): a
# dmp-rollout CSV, a synthetic LCM log and a dmp-bench --sweep line into PNGs, every obstacle
# shape's outlines (shapes), and exit code 2 with one line on bad input.
# Each test function of tests/plot/test_plot.py is one ctest test, run by pytest from .venv; it
# exits 77 (skipped, tests/conftest.py) when the .venv is missing.
set(plot_cases "")
if(NOT DMPFIELD_SANITIZE)  # pure Python: in the Release build only (tests/CMakeLists.txt)
  list(APPEND plot_cases errors sweep)
endif()
if(TARGET dmp-rollout)
  list(APPEND plot_cases rollout)
endif()
if(TARGET dmpfield_lcmtypes_python)
  list(APPEND plot_cases log)
  if(NOT DMPFIELD_SANITIZE)
    list(APPEND plot_cases shapes)  # pure Python (a synthetic log and CSV)
  endif()
endif()
set(plot_environment DMPFIELD_ROOT=${PROJECT_SOURCE_DIR} DMPFIELD_BIN=${CMAKE_BINARY_DIR}/bin
                     DMPFIELD_BUILD=${CMAKE_BINARY_DIR})
foreach(case ${plot_cases})
  add_test(NAME plot.${case}
           COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_LIST_DIR}/test_plot.py::test_${case})
  set_tests_properties(plot.${case} PROPERTIES
    LABELS unit
    SKIP_RETURN_CODE 77
    TIMEOUT 120
    ENVIRONMENT "${plot_environment}")
endforeach()
