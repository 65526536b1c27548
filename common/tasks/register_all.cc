#include "common/tasks/register.h"
#include "common/tasks/ppo_task.h"
#include "common/tasks/train_task.h"

namespace gtos::tasks {

void RegisterAllTasks() {
  RegisterWorkerTasks();
  RegisterTrainTask();
  RegisterPpoTask();
}

}  // namespace gtos::tasks
