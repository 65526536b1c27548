# gtos-trainer: fits the regret MLP (common/regret) on a run's dataset, or with --watch serves the
# train kind on the DDS bus (common/dds/task_server.h) and publishes each model. It links the
# train task only: no planner, no simulator, no job store.
add_executable(gtos-trainer main.cc watch.cc)
target_link_libraries(gtos-trainer PRIVATE gtos_task_train gtos_regret gtos_task_server gtos_dds CLI11::CLI11
  nlohmann_json::nlohmann_json gtos_options)
