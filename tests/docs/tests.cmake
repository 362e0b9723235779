# SPDX-License-Identifier: BSD-3-Clause
# The Markdown pages and the references into them (tests/docs/docs_test.py, Python 3 and git
# only; label unit):
#   docs.links     every relative link and anchor between README.md, docs/*.md, tests/README.md,
#                  CONTRIBUTING.md, CHANGELOG.md, config/README.md and EQUATIONS.md resolves;
#   docs.sections  every `PAGE, "Section"` reference in src/ include/ tests/ tools/ lcmtypes/
#                  config/ names a heading of that page;
#   docs.spdx      every tracked source file has the SPDX line (tools/spdx adds it);
#   docs.readme    README.md is at most 250 lines.
if(DMPFIELD_SANITIZE)  # pure Python: the Release build runs them (tests/CMakeLists.txt, RELEASE_ONLY)
  return()
endif()
find_program(DMPFIELD_PYTHON3 python3)
find_program(DMPFIELD_GIT git)
if(NOT DMPFIELD_PYTHON3 OR NOT DMPFIELD_GIT)
  message(STATUS "docs tests: python3 or git not found, not registered")
  return()
endif()
foreach(case links sections spdx readme)
  add_test(NAME docs.${case}
           COMMAND ${DMPFIELD_PYTHON3} ${CMAKE_CURRENT_LIST_DIR}/docs_test.py ${case})
  set_tests_properties(docs.${case} PROPERTIES LABELS unit SKIP_RETURN_CODE 77
                       ENVIRONMENT "DMPFIELD_ROOT=${PROJECT_SOURCE_DIR}")
endforeach()
