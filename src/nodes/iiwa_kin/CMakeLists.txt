# SPDX-License-Identifier: BSD-3-Clause
# iiwa-kin: command-line forward and inverse kinematics of the iiwa URDF (no LCM).
add_executable(iiwa-kin main.cpp cli.cpp)
target_link_libraries(iiwa-kin
  PRIVATE dmpfield::kinematics dmpfield::config dmpfield_command_line dmpfield_warnings)
