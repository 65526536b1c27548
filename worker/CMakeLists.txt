# gtos-worker: serves the worker task kinds (common/tasks) on the DDS bus (common/dds/task_server.h).
add_executable(gtos-worker worker_main.cc)
target_link_libraries(gtos-worker PRIVATE gtos_tasks_worker gtos_task_server CLI11::CLI11 gtos_options)
