// A role registers the task kinds of its role that it links, and no other (common/tasks/
// register.h): the same source is built twice, as worker_kinds_test (gtos_tasks_worker only) and
// trainer_kinds_test (gtos_tasks_trainer only), GTOS_TEST_ROLE naming the role. The kinds a role
// must know are the registry's (common/config/stage.h), the others must be unknown to it.
#include <gtest/gtest.h>

#include <string>

#include "common/config/stage.h"
#include "common/jobs/runtime.h"
#include "common/tasks/register.h"

namespace gtos::tasks {
namespace {

TEST(RoleKindsTest, ExactlyTheKindsOfTheRole) {
  const std::string role = GTOS_TEST_ROLE;
  if (role == "worker") {
    RegisterWorkerTasks();
  } else {
    RegisterTrainerTasks();
  }
  int mine = 0, others = 0;
  for (const config::Stage& s : config::Stages()) {
    for (const config::StageKind& k : s.kinds) {
      if (k.role == role) {
        ++mine;
        ASSERT_TRUE(jobs::IsKnownTaskKind(k.kind)) << k.kind;
        EXPECT_EQ(jobs::RoleOf(k.kind), role) << k.kind;
      } else {
        ++others;
        EXPECT_FALSE(jobs::IsKnownTaskKind(k.kind)) << k.kind << " is another role's";
      }
    }
  }
  EXPECT_EQ(mine, role == "worker" ? 4 : 2);
  EXPECT_EQ(others, role == "worker" ? 2 : 4);
  // The trainer publishes models from train results only.
  if (role == "trainer") {
    EXPECT_TRUE(static_cast<bool>(jobs::FindTaskKind("train").published_models));
    EXPECT_FALSE(static_cast<bool>(jobs::FindTaskKind("single.ppo").published_models));
  }
}

}  // namespace
}  // namespace gtos::tasks
