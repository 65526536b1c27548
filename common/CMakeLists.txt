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

# The stages, one line each, in the pipeline's default order (cmake/GtosStage.cmake): the stage's
# common part (common/stages/<name>.cc, compiled into gtos_config, with the light libraries it
# needs), then per role its task-kinds sources (common/tasks/<id>_task.cc) and their libraries.
# Its Run is its gtos_stage_run() line in coordinator/CMakeLists.txt.
target_sources(gtos_config PRIVATE stages/report_text.cc)
gtos_stage(synthesize stages/synthesize.cc WORKER tasks/synthesize_task.cc gtos_objective)
gtos_stage(enumerate stages/enumerate.cc WORKER tasks/enumerate_task.cc gtos_objective gtos_game)
gtos_stage(train stages/train.cc gtos_game TRAINER tasks/train_task.cc gtos_regret gtos_space)
gtos_stage(race stages/race.cc gtos_game gtos_stats WORKER tasks/race_task.cc gtos_objective gtos_task_enumerate gtos_control)
gtos_stage(single stages/single.cc WORKER tasks/single_task.cc gtos_planner gtos_objective gtos_rl TRAINER tasks/ppo_task.cc gtos_rl)
