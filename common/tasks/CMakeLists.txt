# The worker side of every task kind: per kind its constant model, runner, job spec and exact
# result codec, registered with common/jobs's registry. One library per kinds source
# (gtos_task_<id> from <id>_task.cc), made by its stage's gtos_stage() line in
# common/CMakeLists.txt with the role that runs it, so that a role links only the kinds it serves
# (gtos-trainer: the trainer kinds — no planner; gtos-worker: the worker kinds — no regret fit).
# RegisterWorkerTasks (gtos-worker), RegisterTrainerTasks (gtos-trainer) and RegisterAllTasks
# (the coordinator); the kinds each registers are generated from the gtos_stage() lines.
add_library(gtos_tasks_worker STATIC register_worker.cc)
target_link_libraries(gtos_tasks_worker PUBLIC gtos_jobs gtos_config PRIVATE gtos_options)
add_library(gtos_tasks_trainer STATIC register_trainer.cc)
target_link_libraries(gtos_tasks_trainer PUBLIC gtos_jobs gtos_config PRIVATE gtos_options)
add_library(gtos_tasks_all STATIC register_all.cc)
target_link_libraries(gtos_tasks_all PUBLIC gtos_tasks_worker gtos_tasks_trainer PRIVATE gtos_options)
