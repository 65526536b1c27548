#include "common/tasks/enumerate_task.h"
#include "common/tasks/race_task.h"
#include "common/tasks/single_task.h"
#include "common/tasks/register.h"
#include "common/tasks/synthesize_task.h"

namespace gtos::tasks {

void RegisterWorkerTasks() {
  RegisterSynthesizeTask();
  RegisterEnumerateTask();
  RegisterRaceTask();
  RegisterSingleTrialsTask();
}

}  // namespace gtos::tasks
