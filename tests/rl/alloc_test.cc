// Rollouts (environment steps, acting, the CleanRL wrappers, autoreset) and PPO updates allocate
// nothing once the trainer exists: malloc/calloc/realloc and the global operator new are
// counted (tests/support/alloc_counter.h).
#include <gtest/gtest.h>

#include "common/rl/cartpole.h"
#include "common/rl/ppo.h"
#include "common/rl/racing_env.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/test_paths.h"

namespace gtos::rl {
namespace {

long CountedIteration(PpoTrainer* t) {
  IterationStats st;
  testing::StartCountingAllocations();
  t->Collect();
  t->Advantages();
  t->Update(1e-4, &st);
  return testing::StopCountingAllocations();
}

TEST(RlAllocation, CartPoleRolloutsAndUpdatesAllocateNothing) {
  PpoConfig c = PpoConfig::CleanRlDiscrete();  // 4 envs x 128, 4 minibatches of 128, 2 slices
  PpoTrainer t(c, [](int) { return std::make_unique<CartPole>(); });
  t.Iterate();  // warm-up: threads, first episodes
  EXPECT_EQ(CountedIteration(&t), 0);
  EXPECT_EQ(CountedIteration(&t), 0);
}

// The racing environment at the paper's shapes per env (84 beams, 64-64), both modes, with the
// continuous wrappers, and a short time limit so that resets happen inside the counted rollouts.
TEST(RlAllocation, RacingRolloutsAndUpdatesAllocateNothing) {
  const TrackModel track = TrackModel::Load(testing::TrackDir("Spielberg"));
  for (RacingMode mode : {RacingMode::kDiscrete, RacingMode::kContinuous}) {
    RacingEnvConfig ec;
    ec.mode = mode;
    ec.time_limit = 2.0;  // 40 steps
    PpoConfig c = PpoConfig::PaperRacing(mode == RacingMode::kContinuous);
    c.num_envs = 3;
    c.num_steps = 100;
    c.num_minibatches = 4;
    c.update_epochs = 2;
    c.total_steps = 10 * 300;
    PpoTrainer t(c, [&](int) { return std::make_unique<RacingEnv>(track, ec); });
    t.Iterate();
    EXPECT_EQ(CountedIteration(&t), 0) << RacingModeName(mode);
    EXPECT_GT(t.episodes().size(), 3u);
  }
}

}  // namespace
}  // namespace gtos::rl
