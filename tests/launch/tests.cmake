# SPDX-License-Identifier: BSD-3-Clause
# tools/launch's pytest suite (tests/launch/, label unit): the command line of
# tools/dmpfield_tools/launch.py (every option, each bad input exits 2 naming it) and its
# orchestration on stand-in nodes (fake_node.py): start order, output routing, summary line,
# exit codes, SIGINT/SIGTERM, SIGKILL after the grace period. No bus, no build: the real closed
# loops through tools/launch are the integration tests. Pure Python, in the Release build only.
# By hand: PYTHONPATH=tools .venv/bin/python -m pytest -q tests/launch
if(DMPFIELD_SANITIZE)
  return()
endif()
set(launch_python ${PROJECT_SOURCE_DIR}/.venv/bin/python)
if(NOT EXISTS ${launch_python})
  message(STATUS "launch tests: ${launch_python} is missing (tools/setup creates it), not registered")
  return()
endif()
add_test(NAME launch.pytest
         COMMAND ${launch_python} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_LIST_DIR})
# PYTHONPATH: the package tools/dmpfield_tools, until tools/ is installed into the .venv.
set_tests_properties(launch.pytest PROPERTIES LABELS unit TIMEOUT 300
                     ENVIRONMENT "DMPFIELD_ROOT=${PROJECT_SOURCE_DIR};PYTHONPATH=${PROJECT_SOURCE_DIR}/tools")
