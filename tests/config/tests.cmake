# SPDX-License-Identifier: BSD-3-Clause
# The configuration library (include/dmpfield/config/, src/config/): the YAML node, the schemas,
# the planner's files, and config/README.md's tables against what the programs load (tests
# named config_*).
if(TARGET dmpfield_config)
  dmpfield_add_test(config_node tests/config/config_node_test.cpp LIBS dmpfield::config)
  dmpfield_add_test(config_schema tests/config/schema_test.cpp RELEASE_ONLY LIBS dmpfield::config)
endif()
if(TARGET dmpfield_planner)
  dmpfield_add_test(config_planner tests/config/planner_config_test.cpp
                    LIBS dmpfield::planner_config)
  if(TARGET dmp-planner)
    add_dependencies(test_config_planner dmp-planner)
  else()
    # Without the LCM processes (DMPFIELD_BUILD_NODES=OFF) there is no dmp-planner to run: ctest
    # lists these three cases as not run (disabled) instead of failing them.
    set_tests_properties(config_planner.planner_exits_2_for_a_bad_urdf
                         config_planner.planner_exits_2_for_bad_bounds
                         config_planner.planner_exits_2_for_a_bad_key_file
                         PROPERTIES DISABLED TRUE)
  endif()
endif()
# config/README.md's generated key tables: every key they document loads at its documented value
# (config_documented_keys), and they are what the programs print with --print-schema
# (config_docs.check runs tools/config-docs --check; tools/config-docs regenerates them).
if(TARGET dmp-rollout AND TARGET dmp-planner AND TARGET iiwa-sim)
  dmpfield_add_test(config_documented_keys tests/config/documented_keys_test.cpp RELEASE_ONLY
                    LIBS dmpfield_rollout dmpfield::planner_config dmpfield::sim_config)
  if(NOT DMPFIELD_SANITIZE)  # it compares text: in the Release build only (tests/CMakeLists.txt)
    add_test(NAME config_docs.check COMMAND ${PROJECT_SOURCE_DIR}/tools/config-docs --check
                                            --bin ${CMAKE_BINARY_DIR}/bin)
    set_tests_properties(config_docs.check PROPERTIES LABELS unit TIMEOUT 60)
  endif()
endif()
# Model files (model_file.hpp): saved and loaded through dmp.model, refused when they do not fit.
if(TARGET dmpfield_planner AND TARGET dmpfield_rollout)
  find_package(nlohmann_json 3.11.2 REQUIRED)
  dmpfield_add_test(config_model_file tests/config/model_file_test.cpp
                    LIBS dmpfield_rollout dmpfield::planner_config nlohmann_json::nlohmann_json)
endif()
# The shapes of obstacles[] entries (box, capsule, plane; issue 18): read, refused with file, key,
# value and expectation, and held to the bounds; dmp-planner and iiwa-sim exit 2 for a bad key.
if(TARGET dmpfield_planner)
  dmpfield_add_test(config_obstacle_shapes tests/config/obstacle_shapes_test.cpp
                    LIBS dmpfield::planner_config)
  if(TARGET dmp-planner AND TARGET iiwa-sim)
    add_dependencies(test_config_obstacle_shapes dmp-planner iiwa-sim)
  else()
    set_tests_properties(config_obstacle_shapes.programs_exit_2_for_a_key_of_another_shape
                         PROPERTIES DISABLED TRUE)
  endif()
endif()
