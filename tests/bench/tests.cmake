# Benchmarks print numbers; they are built (build/bin/dmp-bench) but are not ctest tests.
if(TARGET dmpfield_planner)
  add_executable(dmp-bench ${PROJECT_SOURCE_DIR}/tests/bench/dmp_bench.cpp)
  target_link_libraries(dmp-bench PRIVATE dmpfield_planner dmpfield_command_line dmpfield_warnings)
endif()
