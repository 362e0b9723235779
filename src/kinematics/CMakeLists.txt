# SPDX-License-Identifier: BSD-3-Clause
# Kinematics of serial chains read from URDF: FK, geometric Jacobians, damped pseudo-inverse, IK.
# Eigen in the interface; urdfdom only inside (parsing).
find_package(urdfdom REQUIRED)

add_library(dmpfield_kinematics
  serial_chain.cpp
  chain_data.cpp
  forward_kinematics.cpp
  jacobian.cpp
  damped_pinv.cpp
  inverse_kinematics.cpp
  link_capsule.cpp
  arm_overlap.cpp
)
add_library(dmpfield::kinematics ALIAS dmpfield_kinematics)
target_include_directories(dmpfield_kinematics
  PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>
  PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(dmpfield_kinematics
  PUBLIC Eigen3::Eigen dmpfield
  PRIVATE ${urdfdom_LIBRARIES} dmpfield_warnings)
target_compile_features(dmpfield_kinematics PUBLIC cxx_std_17)
