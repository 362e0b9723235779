# SPDX-License-Identifier: BSD-3-Clause
# Configuration loading (dmpfield_config) and the dmp-rollout process with the experiments of
# config/ (tests named rollout_*).
if(TARGET dmpfield_config)
  dmpfield_add_test(rollout_config_node tests/rollout/config_node_test.cpp LIBS dmpfield::config)
  dmpfield_add_test(rollout_schema tests/rollout/schema_test.cpp RELEASE_ONLY LIBS dmpfield::config)
endif()
if(TARGET dmp-rollout)
  dmpfield_add_test(rollout_sections tests/rollout/sections_test.cpp RELEASE_ONLY LIBS dmpfield_rollout)
  dmpfield_add_test(rollout_experiments tests/rollout/experiments_test.cpp RELEASE_ONLY)
  dmpfield_add_test(rollout_errors tests/rollout/errors_test.cpp)
  if(TARGET test_rollout_experiments)  # RELEASE_ONLY
    add_dependencies(test_rollout_experiments dmp-rollout)
  endif()
  add_dependencies(test_rollout_errors dmp-rollout)
endif()
if(TARGET dmpfield_planner)
  dmpfield_add_test(rollout_planner_config tests/rollout/planner_config_test.cpp
                    LIBS dmpfield::planner_config)
  if(TARGET dmp-planner)
    add_dependencies(test_rollout_planner_config dmp-planner)
  else()
    # Without the LCM processes (DMPFIELD_BUILD_NODES=OFF) there is no dmp-planner to run: ctest
    # lists these three cases as not run (disabled) instead of failing them.
    set_tests_properties(rollout_planner_config.planner_exits_2_for_a_bad_urdf
                         rollout_planner_config.planner_exits_2_for_bad_bounds
                         rollout_planner_config.planner_exits_2_for_a_bad_key_file
                         PROPERTIES DISABLED TRUE)
  endif()
endif()
# config/README.md's generated key tables: every key they document loads at its documented value
# (rollout_documented_keys), and they are what the programs print with --print-schema
# (config_docs.check runs tools/config-docs --check; tools/config-docs regenerates them).
if(TARGET dmp-rollout AND TARGET dmp-planner AND TARGET iiwa-sim)
  dmpfield_add_test(rollout_documented_keys tests/rollout/documented_keys_test.cpp RELEASE_ONLY
                    LIBS dmpfield_rollout dmpfield::planner_config dmpfield::sim_config)
  if(NOT DMPFIELD_SANITIZE)  # it compares text: in the Release build only (tests/CMakeLists.txt)
    add_test(NAME config_docs.check COMMAND ${PROJECT_SOURCE_DIR}/tools/config-docs --check
                                            --bin ${CMAKE_BINARY_DIR}/bin)
    set_tests_properties(config_docs.check PROPERTIES LABELS unit TIMEOUT 60)
  endif()
endif()
