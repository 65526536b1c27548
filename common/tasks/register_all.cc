#include "common/tasks/register.h"
#include "common/tasks/train_task.h"

namespace gtos::tasks {

void RegisterAllTasks() {
  RegisterWorkerTasks();
  RegisterTrainTask();
}

}  // namespace gtos::tasks
