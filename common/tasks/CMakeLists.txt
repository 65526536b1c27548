# The worker side of every task kind: per kind its constant model, runner, job spec and exact
# result codec, registered with common/jobs's registry. One library per kind, so that a role
# links only the kinds it serves (gtos-trainer: train only — no planner, no simulator).
add_library(gtos_task_synthesize STATIC synthesize_task.cc)
target_link_libraries(gtos_task_synthesize PUBLIC gtos_jobs gtos_objective gtos_config PRIVATE gtos_io nlohmann_json::nlohmann_json gtos_options)
add_library(gtos_task_enumerate STATIC enumerate_task.cc)
target_link_libraries(gtos_task_enumerate PUBLIC gtos_jobs gtos_objective gtos_config gtos_game PRIVATE gtos_io nlohmann_json::nlohmann_json gtos_options)
add_library(gtos_task_race STATIC race_task.cc)
target_link_libraries(gtos_task_race PUBLIC gtos_jobs gtos_objective gtos_config gtos_task_enumerate gtos_control PRIVATE gtos_io nlohmann_json::nlohmann_json gtos_options)
add_library(gtos_task_train STATIC train_task.cc)
target_link_libraries(gtos_task_train PUBLIC gtos_jobs gtos_config PRIVATE gtos_regret gtos_space gtos_io nlohmann_json::nlohmann_json gtos_options)
# Table 1 (issue 15): the single-agent trials (worker) and the PPO training (trainer; no planner).
add_library(gtos_task_single STATIC single_task.cc)
target_link_libraries(gtos_task_single PUBLIC gtos_jobs gtos_planner PRIVATE gtos_objective gtos_rl gtos_io nlohmann_json::nlohmann_json gtos_options)
add_library(gtos_task_ppo STATIC ppo_task.cc)
target_link_libraries(gtos_task_ppo PUBLIC gtos_jobs PRIVATE gtos_rl gtos_io nlohmann_json::nlohmann_json gtos_options)
# RegisterWorkerTasks (gtos-worker) and RegisterAllTasks (the coordinator).
add_library(gtos_tasks_worker STATIC register_worker.cc)
target_link_libraries(gtos_tasks_worker PUBLIC gtos_task_synthesize gtos_task_enumerate gtos_task_race gtos_task_single PRIVATE gtos_options)
add_library(gtos_tasks_all STATIC register_all.cc)
target_link_libraries(gtos_tasks_all PUBLIC gtos_tasks_worker gtos_task_train gtos_task_ppo PRIVATE gtos_options)
