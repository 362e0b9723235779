# dmp-planner: the fixed-rate DMP planner process over LCM.
if(NOT DMPFIELD_BUILD_NODES)
  return()
endif()

add_executable(dmp-planner main.cpp planner_node.cpp)
target_include_directories(dmp-planner PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(dmp-planner PRIVATE dmpfield_planner dmpfield::nodes_common dmpfield_warnings)
