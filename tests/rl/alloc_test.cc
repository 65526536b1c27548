// Rollouts (environment steps, acting, the CleanRL wrappers, autoreset) and PPO updates allocate
// nothing once the trainer exists: malloc/calloc/realloc and the global operator new are
// counted (glibc's "replacing malloc" route, as tests/nn/alloc_test.cc).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "common/rl/cartpole.h"
#include "common/rl/ppo.h"
#include "common/rl/racing_env.h"
#include "tests/support/test_paths.h"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
void Count() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t n) noexcept {
  Count();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t m) noexcept {
  Count();
  return __libc_calloc(n, m);
}
void* realloc(void* p, std::size_t n) noexcept {
  Count();
  return __libc_realloc(p, n);
}
void free(void* p) noexcept { __libc_free(p); }
}

void* operator new(std::size_t n) {
  Count();
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }

namespace gtos::rl {
namespace {

long CountedIteration(PpoTrainer* t) {
  IterationStats st;
  g_allocations = 0;
  g_counting = true;
  t->Collect();
  t->Advantages();
  t->Update(1e-4, &st);
  g_counting = false;
  return g_allocations.load();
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
