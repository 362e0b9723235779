# SPDX-License-Identifier: BSD-3-Clause
# The Python module's pytest suite (tests/python/, label unit): every exposed class and function,
# the outputs against dmp-rollout on every config/seed_*.yaml, the ValueErrors and shape refusals.
# It runs the module built in ${CMAKE_BINARY_DIR}/python (src/python/CMakeLists.txt) with the
# module's Python (the .venv's, with pytest from tools/requirements.txt); pure Python and an
# extension module: in the Release build only, as the other Python tests.
if(NOT DMPFIELD_SANITIZE)
  # ruff (pinned in tools/requirements.txt, from .venv) on the tools' package, the tests' Python
  # and docs/'s example, with tools/pyproject.toml's configuration (the top-level pyproject.toml
  # extends it): the lint rules and the formatting, each a test. They need no build.
  set(ruff_paths tools tests docs)
  add_test(NAME python.ruff_check
           COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/ruff check --no-cache ${ruff_paths}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  add_test(NAME python.ruff_format
           COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/ruff format --check --no-cache ${ruff_paths}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python.ruff_check python.ruff_format PROPERTIES LABELS unit TIMEOUT 120)
  if(NOT TARGET _core)
    message(STATUS "python tests: the module is not built (no nanobind), not registered")
    return()
  endif()
  add_test(NAME python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_LIST_DIR})
  set(python_environment DMPFIELD_ROOT=${PROJECT_SOURCE_DIR} DMPFIELD_BIN=${CMAKE_BINARY_DIR}/bin
                         PYTHONPATH=${CMAKE_BINARY_DIR}/python:${CMAKE_CURRENT_LIST_DIR})
  set_tests_properties(python.pytest PROPERTIES LABELS unit TIMEOUT 600
                       ENVIRONMENT "${python_environment}")
endif()
