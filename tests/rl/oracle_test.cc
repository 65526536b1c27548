// The CleanRL oracle (issue 15): discrete PPO with ppo.py's defaults on CartPole-v1 reaches a
// mean return over its last 20 episodes of at least 450 at 500k steps for each of seeds 1-3, as
// CleanRL's own ppo.py does on this machine (493, 498, 465; docs/references.md#cleanrl-ppo).
// Prints each seed's return and steps/s.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include "common/rl/cartpole.h"
#include "common/rl/ppo.h"

namespace gtos::rl {
namespace {

class CleanRlOracle : public ::testing::TestWithParam<int> {};

TEST_P(CleanRlOracle, CartPoleMeanReturnOfTheLast20EpisodesIsAtLeast450) {
  PpoConfig c = PpoConfig::CleanRlDiscrete();
  c.seed = static_cast<std::uint64_t>(GetParam());
  PpoTrainer t(c, [](int) { return std::make_unique<CartPole>(); });
  const auto t0 = std::chrono::steady_clock::now();
  TrainPpo(&t, {});
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& eps = t.episodes();
  ASSERT_GE(eps.size(), 20u);
  double mean = 0.0;
  for (std::size_t i = eps.size() - 20; i < eps.size(); ++i) mean += eps[i].ret / 20.0;
  std::printf("seed %d: %lld steps, %zu episodes, mean return of the last 20 = %.1f, %.0f steps/s (%.1f s)\n", GetParam(),
              static_cast<long long>(t.global_step()), eps.size(), mean, static_cast<double>(t.global_step()) / s, s);
  EXPECT_EQ(t.global_step(), 499712);  // 976 iterations of 512, as CleanRL
  EXPECT_GE(mean, 450.0);
}

INSTANTIATE_TEST_SUITE_P(Seeds, CleanRlOracle, ::testing::Values(1, 2, 3));

}  // namespace
}  // namespace gtos::rl
