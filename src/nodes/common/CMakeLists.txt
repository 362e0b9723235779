# SPDX-License-Identifier: BSD-3-Clause
# Helpers shared by the LCM nodes: message checks, obstacle tables, senders, logging, loops.
# (The command-line parser, command_line.cpp, is the target dmpfield_command_line of
# src/nodes/CMakeLists.txt: it has no LCM dependency; the programs link it themselves.)
# Dependencies are PUBLIC only where these headers include them (LCM, the message types, threads,
# the core's ObstacleSet); libsodium and the command line (key_option) are private.
add_library(dmpfield_nodes_common STATIC
  async_log.cpp
  lcm_loop.cpp
  log_rate.cpp
  message_auth.cpp
  message_checks.cpp
  obstacle_messages.cpp
  sender.cpp
)
add_library(dmpfield::nodes_common ALIAS dmpfield_nodes_common)
target_include_directories(dmpfield_nodes_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
find_package(Threads REQUIRED)
# libsodium (Debian libsodium-dev >= 1.0.18, tools/setup): keyed BLAKE2b for message_auth.cpp.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium>=1.0.18)
target_link_libraries(dmpfield_nodes_common
  PUBLIC dmpfield_lcmtypes lcm Threads::Threads dmpfield
  PRIVATE dmpfield_command_line dmpfield_warnings PkgConfig::SODIUM)
