# The domain core: one library per area, no process logic. Constant models (track, vehicle
# parameters) are shared read-only; mutable state (sim state, scratch) is owned per rollout.
add_subdirectory(core)
add_subdirectory(track)
add_subdirectory(sim)
add_subdirectory(raceline)
add_subdirectory(control)
add_subdirectory(viz)
# Areas that build on the above; each folder has its own CMakeLists.txt.
foreach(area io stats planner opt game nn rl dds)
  if(NOT area IN_LIST GTOS_SKIP_AREAS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
