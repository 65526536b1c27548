// Which task kinds a program serves. Each kind lives in its own library (synthesize_task,
// enumerate_task, race_task, train_task), so a program links only the kinds it registers:
// gtos-worker the worker kinds, gtos-trainer the train kind, the coordinator all of them (it
// runs jobs in process and checks every result it is sent).
#pragma once

namespace gtos::tasks {

// synthesize.eval, enumerate.subtree, race.h2h.
void RegisterWorkerTasks();
// The worker kinds and train.
void RegisterAllTasks();

}  // namespace gtos::tasks
