# SPDX-License-Identifier: BSD-3-Clause
# iiwa-sim: ODE simulation of the iiwa over LCM, in three libraries:
# - dmpfield_arm_sim, the simulator core (arm_model, arm_simulator, arm_world, arm_contacts): ODE
#   and the kinematics (the URDF parsed once, by SerialChain); no LCM, no YAML, no node headers.
#   Tests link it directly.
# - dmpfield_sim_config, the simulator's configuration file (sim_config): YAML through
#   dmpfield_config, no ODE and no LCM.
# - dmpfield_iiwa_sim, the LCM process (sim_node, sim_messages, drake_driver) on both.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)

add_library(dmpfield_arm_sim STATIC
  arm_model.cpp
  arm_contacts.cpp
  arm_simulator.cpp
  arm_world.cpp
)
add_library(dmpfield::arm_sim ALIAS dmpfield_arm_sim)
target_include_directories(dmpfield_arm_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(dmpfield_arm_sim
  PUBLIC dmpfield dmpfield::kinematics PkgConfig::ODE
  PRIVATE dmpfield_warnings)

add_library(dmpfield_sim_config STATIC sim_config.cpp)
add_library(dmpfield::sim_config ALIAS dmpfield_sim_config)
target_include_directories(dmpfield_sim_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(dmpfield_sim_config
  PUBLIC dmpfield::config Eigen3::Eigen
  PRIVATE dmpfield_warnings)

add_library(dmpfield_iiwa_sim STATIC
  drake_driver.cpp
  sim_messages.cpp
  sim_node.cpp
)
add_library(dmpfield::iiwa_sim ALIAS dmpfield_iiwa_sim)
target_link_libraries(dmpfield_iiwa_sim
  PUBLIC dmpfield_arm_sim dmpfield_sim_config dmpfield::nodes_common
  PRIVATE dmpfield_warnings)

add_executable(iiwa-sim main.cpp)
target_link_libraries(iiwa-sim PRIVATE dmpfield_iiwa_sim dmpfield_command_line dmpfield_warnings)
