# SPDX-License-Identifier: BSD-3-Clause
# Configuration files: a checked YAML reader and the shared sections (dmp, demo, obstacles).
# yaml-cpp stays private: the headers do not include it.
add_library(dmpfield_config
  bounds_config.cpp
  config_node.cpp
  data_dir.cpp
  dmp_config.cpp
  demo_config.cpp
  obstacle_config.cpp
  schema.cpp
  schema_doc.cpp
)
add_library(dmpfield::config ALIAS dmpfield_config)
target_link_libraries(dmpfield_config PUBLIC dmpfield PRIVATE yaml-cpp dmpfield_warnings)

if(DMPFIELD_PYTHON_ONLY)  # no planner in the Python package's build
  return()
endif()
# Learned DMPs as JSON model files (model_file.hpp): nlohmann-json (Debian nlohmann-json3-dev,
# header only) stays private, as yaml-cpp does.
find_package(nlohmann_json 3.11.2 REQUIRED)
add_library(dmpfield_model model_file.cpp)
add_library(dmpfield::model ALIAS dmpfield_model)
target_link_libraries(dmpfield_model PUBLIC dmpfield_config PRIVATE nlohmann_json::nlohmann_json dmpfield_warnings)

# The planner's configuration: the `planner` section and the experiment's other sections read
# into dmpfield_planner's plain types, the URDF read once into the chain, make_planner().
add_library(dmpfield_planner_config planner_config.cpp)
add_library(dmpfield::planner_config ALIAS dmpfield_planner_config)
target_link_libraries(dmpfield_planner_config
  PUBLIC dmpfield_config dmpfield_model dmpfield_planner dmpfield_kinematics
  PRIVATE dmpfield_warnings)
