// gtos-trainer --watch (issue 8): a task server of role "trainer" on the DDS bus
// (common/dds/task_server.h) that takes train jobs (common/tasks/train_task.h: the dataset
// arrives as job assets), returns
// the model directory to the coordinator, and publishes the model file with its sidecar on
// gtos_model in the run's partition. The writer of every model it published stays alive as
// long as the process, so race clients that start later still pull it (transient-local).
#pragma once

#include <string>

namespace gtos::trainer {

struct WatchOptions {
  std::string id;          // empty: <host>-<pid>
  std::string cache_dir;   // empty: the worker default
  std::string model_name = "regret_mlp";
  std::string run_id;      // serve only this run (TaskServerOptions::run_id); empty: every run
  std::string fault;       // test only: TaskServerOptions::fault
  bool log = true;
};

int RunWatch(const WatchOptions& options);

}  // namespace gtos::trainer
