# Helpers shared by the LCM nodes: command lines, message checks, the simulator's configuration.
# The command-line parser has no LCM dependency: every program links it (iiwa-kin, dmp-bench too).
add_library(dmpfield_command_line STATIC command_line.cpp)
target_include_directories(dmpfield_command_line PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(dmpfield_command_line PRIVATE dmpfield_warnings)

if(NOT DMPFIELD_BUILD_NODES)
  return()
endif()

add_library(dmpfield_nodes_common STATIC
  async_log.cpp
  lcm_loop.cpp
  message_checks.cpp
  obstacle_messages.cpp
  sender.cpp
  sim_config.cpp
)
add_library(dmpfield::nodes_common ALIAS dmpfield_nodes_common)
target_include_directories(dmpfield_nodes_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
find_package(Threads REQUIRED)
target_link_libraries(dmpfield_nodes_common
  PUBLIC dmpfield_command_line dmpfield_lcmtypes lcm Threads::Threads dmpfield_config
  PRIVATE dmpfield_warnings)
