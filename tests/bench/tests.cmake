# SPDX-License-Identifier: BSD-3-Clause
# Benchmarks print numbers; they are built (build/bin/dmp-bench) but are not ctest tests.
# A benchmark: in the Release build only (the sanitizer build measures nothing).
if(TARGET dmpfield_planner AND TARGET dmpfield_iiwa_sim AND NOT DMPFIELD_SANITIZE)
  add_executable(dmp-bench ${PROJECT_SOURCE_DIR}/tests/bench/dmp_bench.cpp)
  target_include_directories(dmp-bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(dmp-bench
    PRIVATE dmpfield_planner_config dmpfield_iiwa_sim dmpfield_command_line dmpfield_warnings)
endif()
