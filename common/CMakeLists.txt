# The domain core: one library per area, no process logic. Constant models (track, vehicle
# parameters) are shared read-only; mutable state (sim state, scratch) is owned per rollout.
add_subdirectory(core)
add_subdirectory(track)
add_subdirectory(sim)
add_subdirectory(raceline)
add_subdirectory(control)
add_subdirectory(viz)
