# iiwa-sim: ODE simulation of the iiwa over LCM. The simulator core (dmpfield_iiwa_sim) has no LCM
# dependency of its own besides the message types used by sim_node.cpp; tests link it directly.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(urdfdom REQUIRED)

add_library(dmpfield_iiwa_sim STATIC
  arm_model.cpp
  arm_simulator.cpp
  drake_driver.cpp
  sim_node.cpp
)
add_library(dmpfield::iiwa_sim ALIAS dmpfield_iiwa_sim)
target_include_directories(dmpfield_iiwa_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_include_directories(dmpfield_iiwa_sim SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(dmpfield_iiwa_sim
  PUBLIC dmpfield::kinematics dmpfield::config dmpfield::nodes_common PkgConfig::ODE lcm
  PRIVATE ${urdfdom_LIBRARIES} dmpfield_warnings)

add_executable(iiwa-sim main.cpp)
target_link_libraries(iiwa-sim PRIVATE dmpfield_iiwa_sim dmpfield_warnings)
