# SPDX-License-Identifier: BSD-3-Clause
# Fuzz targets: the nodes' message receive-and-check paths, configuration loading (YAML, CSV),
# the model file loader (JSON) and the URDF path. With DMPFIELD_FUZZ (tools/fuzz, clang) each is a libFuzzer binary fuzz_NAME.
# In every other build each is linked with a replay driver, and ctest replays the committed
# corpus tests/fuzz/corpus/NAME/ (seeds and the regression inputs of past findings) through it.
set(fuzz_corpus ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus)
set(fuzz_libs_config dmpfield_planner_config)
set(fuzz_libs_urdf dmpfield_kinematics)
set(fuzz_libs_model dmpfield_model)
set(fuzz_names config urdf model)
if(TARGET dmpfield_planner_node)
  set(fuzz_libs_messages dmpfield::planner_node)
  list(APPEND fuzz_names messages)
  add_executable(fuzz_make_seeds ${PROJECT_SOURCE_DIR}/tests/fuzz/make_seeds.cpp)
  target_link_libraries(fuzz_make_seeds PRIVATE dmpfield_lcmtypes dmpfield_warnings Eigen3::Eigen)
  target_include_directories(fuzz_make_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endif()
foreach(name ${fuzz_names})
  set(source ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_${name}.cpp)
  if(DMPFIELD_FUZZ)
    set(target fuzz_${name})
    add_executable(${target} ${source})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    set(target fuzz_replay_${name})
    add_executable(${target} ${source} ${PROJECT_SOURCE_DIR}/tests/fuzz/replay_main.cpp)
    add_test(NAME fuzz.${name}_corpus COMMAND ${target} ${fuzz_corpus}/${name})
    # DMPFIELD_ROOT: the configs' default URDF is found in the source tree wherever the build is.
    set_tests_properties(fuzz.${name}_corpus PROPERTIES LABELS unit TIMEOUT 120
                         ENVIRONMENT "DMPFIELD_ROOT=${PROJECT_SOURCE_DIR}")
  endif()
  target_compile_definitions(${target} PRIVATE DMPFIELD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${target} PRIVATE ${fuzz_libs_${name}} dmpfield_warnings)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()
