#include "common/tasks/register.h"

namespace gtos::tasks {

void RegisterAllTasks() {
  RegisterWorkerTasks();
  RegisterTrainerTasks();
}

}  // namespace gtos::tasks
