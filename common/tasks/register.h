// Which task kinds a program serves. Each stage's task kinds live in their own libraries
// (gtos_task_<id>, one per common/tasks/<id>_task.cc, made by the stage's gtos_stage() line in
// common/CMakeLists.txt with the role that runs them), so a program links only the kinds of its
// role: gtos-worker the worker kinds, gtos-trainer the trainer kinds, the coordinator all of them
// (it runs jobs in process and checks every result it is sent).
//
// A kinds library registers its kinds with GTOS_TASK_KINDS(<id>) { jobs::RegisterTaskKind(...); },
// written inside namespace gtos::tasks of <id>_task.cc; cmake/GtosStage.cmake generates, per role,
// the function that calls every linked library's registration in the order of the gtos_stage()
// lines. Each Register* below then checks the result against the stage registry
// (common/config/stage.h): every kind a stage declares for the role is registered, with that role.
#pragma once

namespace gtos::tasks {

// Every linked kind of role "worker" (gtos-worker).
void RegisterWorkerTasks();
// Every linked kind of role "trainer" (gtos-trainer --watch).
void RegisterTrainerTasks();
// Both (the coordinator).
void RegisterAllTasks();

}  // namespace gtos::tasks

// Defines the registration function of one kinds library: GTOS_TASK_KINDS(race) { ... } inside
// namespace gtos::tasks of common/tasks/race_task.cc.
#define GTOS_TASK_KINDS(id) void GtosRegisterTaskKinds_##id()
