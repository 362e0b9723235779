# SPDX-License-Identifier: BSD-3-Clause
# Teaching, the whole path with the real processes (tests/teach/test_teach.py, pytest from .venv;
# label integration: tools/teach in a private network namespace, tools/launch --isolated):
# tools/teach -> dmp-learn -> the planner with an unseen obstacle -> tools/replay --check. In
# both builds (tools/test runs the integration label in the sanitizer build's stage 4).
if(NOT TARGET dmp-learn OR NOT TARGET dmpfield_lcmtypes_python)
  return()
endif()
add_test(NAME teach.whole_path
         COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python -m pytest -q -s -p no:cacheprovider
                 ${CMAKE_CURRENT_LIST_DIR}/test_teach.py::test_whole_path)
# PYTHONPATH: this checkout's tools/ (dmpfield_tools: tools/teach, tools/plot, tools/launch), not
# whichever one the .venv's .pth file names.
set(teach_environment DMPFIELD_ROOT=${PROJECT_SOURCE_DIR} DMPFIELD_BIN=${CMAKE_BINARY_DIR}/bin
                      DMPFIELD_BUILD=${CMAKE_BINARY_DIR} PYTHONPATH=${PROJECT_SOURCE_DIR}/tools)
set_tests_properties(teach.whole_path PROPERTIES LABELS integration SKIP_RETURN_CODE 77
                     TIMEOUT ${dmpfield_timeout_300} ENVIRONMENT "${teach_environment}")
# dmp-learn --plot: the PNG of demonstration against rollout drawn by tools/plot (unit, both modes).
foreach(mode pose joint)
  add_test(NAME teach.learn_plot_${mode}
           COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python -m pytest -q -s -p no:cacheprovider
                   "${CMAKE_CURRENT_LIST_DIR}/test_teach.py::test_learn_plot[${mode}]")
  set_tests_properties(teach.learn_plot_${mode} PROPERTIES LABELS unit SKIP_RETURN_CODE 77
                       TIMEOUT 120 ENVIRONMENT "${teach_environment}")
endforeach()
# tools/teach's flange-pose waypoints through iiwa-kin ik (--print-joints: no processes started).
if(TARGET iiwa-kin)
  add_test(NAME teach.pose_waypoints
           COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python -m pytest -q -s -p no:cacheprovider
                   ${CMAKE_CURRENT_LIST_DIR}/test_teach.py::test_pose_waypoints)
  set_tests_properties(teach.pose_waypoints PROPERTIES LABELS unit SKIP_RETURN_CODE 77
                       TIMEOUT 120 ENVIRONMENT "${teach_environment}")
endif()
# tools/teach --jog driven by a script through a pipe (iiwa-sim and dmp-logger in a private
# network namespace): joint and flange steps, the limit refusal, the recorded log.
if(TARGET iiwa-sim AND TARGET dmp-logger)
  add_test(NAME teach.jog
           COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python -m pytest -q -s -p no:cacheprovider
                   ${CMAKE_CURRENT_LIST_DIR}/test_teach.py::test_jog)
  set_tests_properties(teach.jog PROPERTIES LABELS integration SKIP_RETURN_CODE 77
                       TIMEOUT ${dmpfield_timeout_300} ENVIRONMENT "${teach_environment}")
endif()
# dmp-learn with `dmp: {type: rhythmic}`: a periodic csv into a version 2 rhythmic model (unit).
add_test(NAME teach.learn_rhythmic
         COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python -m pytest -q -s -p no:cacheprovider
                 ${CMAKE_CURRENT_LIST_DIR}/test_teach.py::test_learn_rhythmic)
set_tests_properties(teach.learn_rhythmic PROPERTIES LABELS unit SKIP_RETURN_CODE 77
                     TIMEOUT 120 ENVIRONMENT "${teach_environment}")
