# gtos-trainer: fits the regret MLP (common/regret) on a run's dataset, or with --watch serves the
# trainer task kinds on the DDS bus (common/dds/task_server.h: train, and single.ppo for Table 1)
# and publishes each model. It links the trainer kinds only (gtos_tasks_trainer): no planner, no
# job store; PPO's kind and commands bring the simulator (common/rl trains on common/sim).
add_executable(gtos-trainer main.cc watch.cc)
target_link_libraries(gtos-trainer PRIVATE gtos_tasks_trainer gtos_regret gtos_task_server gtos_dds CLI11::CLI11
  nlohmann_json::nlohmann_json gtos_options)

# `gtos-trainer ppo` / `ppo-eval` (issue 15), when the rl area is built: PPO trains on the
# simulator (common/sim through common/rl), not on the planner.
if(TARGET gtos_rl)
  target_sources(gtos-trainer PRIVATE ppo_command.cc)
  target_compile_definitions(gtos-trainer PRIVATE GTOS_HAVE_RL=1)
  target_link_libraries(gtos-trainer PRIVATE gtos_rl gtos_viz)
  target_compile_options(gtos-trainer PRIVATE ${GTOS_OPT_EIGEN_WARNING_FIX})
endif()
