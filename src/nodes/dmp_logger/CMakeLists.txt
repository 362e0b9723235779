# SPDX-License-Identifier: BSD-3-Clause
# dmp-logger: records every LCM message to an LCM log file (tools/launch --log).
add_executable(dmp-logger main.cpp)
target_link_libraries(dmp-logger PRIVATE dmpfield_command_line lcm dmpfield_warnings)
