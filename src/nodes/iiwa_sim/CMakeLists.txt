# SPDX-License-Identifier: BSD-3-Clause
# iiwa-sim: ODE simulation of the iiwa over LCM, on the simulator core (src/sim/,
# dmpfield_arm_sim: ODE and the kinematics, no LCM) and two libraries of this folder:
# - dmpfield_sim_config, the simulator's configuration file (sim_config): YAML through
#   dmpfield_config, no ODE and no LCM.
# - dmpfield_iiwa_sim, the LCM process (sim_node, sim_messages, sim_link, sim_translators,
#   drake_driver) on both.
add_library(dmpfield_sim_config STATIC sim_config.cpp)
add_library(dmpfield::sim_config ALIAS dmpfield_sim_config)
# sim/sim_parameters.hpp (header only) from the core, without linking ODE.
target_include_directories(dmpfield_sim_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/.. ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(dmpfield_sim_config
  PUBLIC dmpfield::config Eigen3::Eigen
  PRIVATE dmpfield_warnings)

add_library(dmpfield_iiwa_sim STATIC
  drake_driver.cpp
  sim_link.cpp
  sim_messages.cpp
  sim_node.cpp
  sim_translators.cpp
)
add_library(dmpfield::iiwa_sim ALIAS dmpfield_iiwa_sim)
target_link_libraries(dmpfield_iiwa_sim
  PUBLIC dmpfield_arm_sim dmpfield_sim_config dmpfield::nodes_common
  PRIVATE dmpfield_warnings)

add_executable(iiwa-sim main.cpp)
target_link_libraries(iiwa-sim PRIVATE dmpfield_iiwa_sim dmpfield_command_line dmpfield_warnings)
