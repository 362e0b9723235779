# SPDX-License-Identifier: BSD-3-Clause
# dmp-learn: recorded arm motion (LCM logs of IIWA_STATUS or drake.lcmt_iiwa_status, csv files)
# into a model file (dmpfield/config/model_file.hpp). The logic is a library so that tests call it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium>=1.0.18)
add_library(dmpfield_learn STATIC learn.cpp)
target_include_directories(dmpfield_learn PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(dmpfield_learn
  PUBLIC dmpfield_planner_config dmpfield_model
  PRIVATE dmpfield_nodes_common dmpfield_command_line PkgConfig::SODIUM dmpfield_warnings)

add_executable(dmp-learn main.cpp)
target_link_libraries(dmp-learn PRIVATE dmpfield_learn dmpfield_command_line dmpfield_warnings)
