// The coordinator's stages run their jobs through the task registry, as gtos-coordinator does:
// register every kind before the tests run.
#include "common/tasks/register.h"

namespace {
[[maybe_unused]] const bool kRegistered = (gtos::tasks::RegisterAllTasks(), true);
}  // namespace
