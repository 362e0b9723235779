# SPDX-License-Identifier: BSD-3-Clause
# dmp-rollout: offline experiments from a configuration file (no LCM). The logic is a library so
# that tests can call it; main.cpp only forwards the command line. The `rollout` section of a
# configuration (rollout_config) is dmp-rollout's alone, so it lives here.
add_library(dmpfield_rollout STATIC rollout_config.cpp experiment.cpp rollout.cpp cli.cpp)
target_include_directories(dmpfield_rollout PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(dmpfield_rollout PUBLIC dmpfield::config dmpfield::model PRIVATE dmpfield_command_line dmpfield_warnings)

add_executable(dmp-rollout main.cpp)
target_link_libraries(dmp-rollout PRIVATE dmpfield_rollout dmpfield_warnings)
