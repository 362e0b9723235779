# Helpers shared by the LCM nodes: command lines, message checks, the simulator's configuration.
if(NOT DMPFIELD_BUILD_NODES)
  return()
endif()

add_library(dmpfield_nodes_common STATIC
  async_log.cpp
  command_line.cpp
  lcm_loop.cpp
  message_checks.cpp
  obstacle_messages.cpp
  sim_config.cpp
)
add_library(dmpfield::nodes_common ALIAS dmpfield_nodes_common)
target_include_directories(dmpfield_nodes_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
find_package(Threads REQUIRED)
target_link_libraries(dmpfield_nodes_common
  PUBLIC dmpfield_lcmtypes lcm Threads::Threads dmpfield_config
  PRIVATE dmpfield_warnings)
