# The domain core: one library per area, no process logic. Constant models (track, vehicle
# parameters) are shared read-only; mutable state (sim state, scratch) is owned per rollout.
add_subdirectory(core)
add_subdirectory(track)
add_subdirectory(sim)
add_subdirectory(raceline)
add_subdirectory(control)
add_subdirectory(viz)
# Areas that build on the above; each folder has its own CMakeLists.txt. config (the run config),
# jobs (the task runtime), objective (the Objective Space on the simulator), regret (the model's
# fit), tasks (the worker side of every task kind) are what the role programs share; rl is PPO
# (the single-agent comparison).
foreach(area io stats planner opt game nn rl dds config jobs objective regret tasks report)
  if(NOT area IN_LIST GTOS_SKIP_AREAS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
