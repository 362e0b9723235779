# One folder per process; each folder's CMakeLists.txt finds what it needs (LCM, ODE, urdfdom).
# Helpers shared by the LCM nodes (option parsing, message checks, the simulator's config).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/common/CMakeLists.txt)
  add_subdirectory(common)
endif()
foreach(node iiwa_kin iiwa_sim dmp_planner obstacle_send goal_send dmp_rollout dmp_monitor dmp_replay)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${node}/CMakeLists.txt)
    add_subdirectory(${node})
  endif()
endforeach()
