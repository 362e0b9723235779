# SPDX-License-Identifier: BSD-3-Clause
# obstacle-send: publishes obstacles on OBSTACLES from the command line.
add_library(dmpfield_obstacle_send STATIC obstacle_sender.cpp)
target_include_directories(dmpfield_obstacle_send PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(dmpfield_obstacle_send
  PUBLIC dmpfield::nodes_common dmpfield_command_line
  PRIVATE dmpfield_warnings)

add_executable(obstacle-send main.cpp)
target_link_libraries(obstacle-send PRIVATE dmpfield_obstacle_send lcm dmpfield_warnings)
