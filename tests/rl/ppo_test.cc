// The PPO trainer: reproducible for a seed whatever the thread count, the truncation
// bootstrap, the CleanRL wrappers' statistics, config errors naming the flag, and a continuous
// policy that learns a task with a known optimum.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <string>

#include "common/core/error.h"
#include "common/rl/cartpole.h"
#include "common/rl/ppo.h"
#include "tests/rl/toy_envs.h"

namespace gtos::rl {
namespace {

PpoConfig SmallCartPole(int threads, std::uint64_t seed = 1) {
  PpoConfig c = PpoConfig::CleanRlDiscrete();
  c.num_steps = 32;
  c.total_steps = 3 * 4 * 32;
  c.threads = threads;
  c.seed = seed;
  return c;
}

EnvFactory CartPoles() {
  return [](int) { return std::make_unique<CartPole>(); };
}

void ExpectSameEpisodes(const std::vector<EpisodeRecord>& a, const std::vector<EpisodeRecord>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].global_step, b[i].global_step);
    EXPECT_EQ(a[i].ret, b[i].ret);
    EXPECT_EQ(a[i].env, b[i].env);
  }
}

TEST(Ppo, BitwiseReproducibleForASeedAndAnyThreadCount) {
  PpoTrainer one(SmallCartPole(1), CartPoles()), two(SmallCartPole(2), CartPoles()), again(SmallCartPole(2), CartPoles());
  TrainPpo(&one, {});
  TrainPpo(&two, {});
  TrainPpo(&again, {});
  EXPECT_EQ(one.iteration(), 3);
  EXPECT_EQ(one.global_step(), 384);
  EXPECT_TRUE(one.params() == two.params());
  EXPECT_TRUE(two.params() == again.params());
  EXPECT_GT(one.episodes().size(), 4u);  // random CartPole episodes last ~20 steps
  ExpectSameEpisodes(one.episodes(), two.episodes());
  // Training moved the parameters, and another seed gives others.
  PpoTrainer fresh(SmallCartPole(1), CartPoles()), other(SmallCartPole(1, 2), CartPoles());
  TrainPpo(&other, {});
  EXPECT_FALSE(fresh.params() == one.params());
  EXPECT_FALSE(other.params() == one.params());
}

PpoConfig SmallPoint(int threads) {
  PpoConfig c = PpoConfig::CleanRlContinuous();
  c.num_envs = 3;
  c.num_steps = 40;
  c.num_minibatches = 4;
  c.update_epochs = 3;
  c.total_steps = 4 * 120;
  c.threads = threads;
  return c;
}

TEST(Ppo, ContinuousWithWrappersIsReproducibleAcrossThreads) {
  auto make = [](int) { return std::make_unique<testing::PointEnv>(); };
  PpoTrainer one(SmallPoint(1), make), two(SmallPoint(2), make);
  TrainPpo(&one, {});
  TrainPpo(&two, {});
  EXPECT_TRUE(one.params() == two.params());
  ExpectSameEpisodes(one.episodes(), two.episodes());
  const PolicyModel a = one.Snapshot(), b = two.Snapshot();
  EXPECT_TRUE(a == b);
  ASSERT_TRUE(a.normalize_obs);
  // obs[1] is always 1: pooled mean ≈ 1 (the prior count 1e-4 per env pulls it down a hair).
  EXPECT_NEAR(a.obs_mean[1], 1.0f, 1e-5f);
  EXPECT_LT(a.obs_scale[1], 1e-2f);
  // log_std moved away from its init 0.
  EXPECT_NE(a.params[one.layout().log_std_offset()], 0.0f);
}

// With bootstrap_truncation the reward of the step that hits the time limit gets γ·V(final obs);
// without, it stays 1 (CleanRL). CounterEnv truncates after 3 steps.
TEST(Ppo, TruncationBootstrapAddsTheFinalObservationsValue) {
  for (bool boot : {false, true}) {
    PpoConfig c = PpoConfig::CleanRlDiscrete();
    c.num_envs = 1;
    c.num_steps = 8;
    c.num_minibatches = 2;
    c.total_steps = 8;
    c.bootstrap_truncation = boot;
    PpoTrainer t(c, [](int) { return std::make_unique<testing::CounterEnv>(3); });
    PolicyRunner runner(t.Snapshot());  // the parameters the rollout acts with
    t.Collect();
    const std::vector<float> final_obs{0.3f};
    const float v = runner.Value(final_obs);
    for (int i = 0; i < 8; ++i) {
      const bool truncating = i == 2 || i == 5;
      const float want = boot && truncating ? static_cast<float>(1.0 + 0.99 * static_cast<double>(v)) : 1.0f;
      EXPECT_EQ(t.rewards()[static_cast<std::size_t>(i)], want) << "step " << i << " bootstrap " << boot;
    }
  }
}

TEST(RunningStats, MatchesTheSampleMomentsAndClipsRewards) {
  RunningMeanStd s(1);
  double sum = 0.0, sq = 0.0;
  const int n = 1000;
  for (int i = 0; i < n; ++i) {
    const double x = std::sin(0.1 * i) + 0.5;
    const float xf = static_cast<float>(x);
    s.Update(std::span<const float>(&xf, 1));
    sum += static_cast<double>(xf);
    sq += static_cast<double>(xf) * static_cast<double>(xf);
  }
  const double mean = sum / n, var = sq / n - mean * mean;
  EXPECT_NEAR(s.mean[0], mean, 1e-6);
  EXPECT_NEAR(s.var[0], var, 1e-6);
  EXPECT_NEAR(s.count, n + 1e-4, 1e-9);
  // A merge of two halves equals the whole.
  RunningMeanStd a(1), b(1);
  for (int i = 0; i < 10; ++i) {
    const float x = static_cast<float>(i * i);
    (i < 4 ? a : b).Update(std::span<const float>(&x, 1));
  }
  RunningMeanStd whole(1);
  for (int i = 0; i < 10; ++i) {
    const float x = static_cast<float>(i * i);
    whole.Update(std::span<const float>(&x, 1));
  }
  a.Merge(b);
  // Σ i² = 285 over 10 samples and two prior counts of 1e-4 (mean 0): 285/(10 + 2e-4).
  EXPECT_NEAR(a.mean[0], 285.0 / (10.0 + 2e-4), 1e-10);
  EXPECT_NEAR(whole.mean[0], 285.0 / (10.0 + 1e-4), 1e-10);
  // Population variance of 0, 1, 4, ..., 81: 1533.3 − 28.5² = 721.05 (the priors move it < 0.05).
  EXPECT_NEAR(a.var[0], 721.05, 0.05);
  EXPECT_NEAR(whole.var[0], 721.05, 0.05);
  // γ = 0 and a constant reward: R = 1 always, its variance → 0, so r/σ_R hits the clip.
  RewardNormalizer rn(0.0, 10.0);
  double last = 0.0;
  for (int i = 0; i < 100; ++i) last = rn.Apply(1.0, false);
  EXPECT_EQ(last, 10.0);
}

TEST(PpoConfig, ErrorsNameTheFlag) {
  auto message = [](const PpoConfig& c) {
    try {
      c.Validate();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  PpoConfig c;
  c.num_minibatches = 3;  // 512 is not divisible by 3
  EXPECT_NE(message(c).find("--minibatches 3 must divide the batch of 512"), std::string::npos) << message(c);
  c = PpoConfig{};
  c.total_steps = 100;
  EXPECT_NE(message(c).find("--steps 100 is less than one batch"), std::string::npos) << message(c);
  c = PpoConfig{};
  c.lr = -1;
  EXPECT_NE(message(c).find("--lr"), std::string::npos);
  c = PpoConfig{};
  c.threads = 0;
  EXPECT_NE(message(c).find("--threads"), std::string::npos);
  EXPECT_EQ(message(PpoConfig{}), "");
  EXPECT_EQ(PpoConfig{}.num_iterations(), 976);  // CleanRL: 500000 // 512
}

// The paper's racing settings (issue 15).
TEST(PpoConfig, PaperRacingSettings) {
  const PpoConfig c = PpoConfig::PaperRacing(true), d = PpoConfig::PaperRacing(false);
  for (const PpoConfig* p : {&c, &d}) {
    EXPECT_EQ(p->batch_size(), 7000);
    EXPECT_EQ(p->num_iterations(), 142);  // 994,000 steps, CleanRL's floor
    EXPECT_EQ(p->gamma, 0.99);
    EXPECT_EQ(p->gae_lambda, 0.95);
    EXPECT_EQ(p->clip_coef, 0.2);
    EXPECT_EQ(p->vf_coef, 0.5);
    EXPECT_EQ(p->max_grad_norm, 0.5);
    EXPECT_TRUE(p->anneal_lr);
    EXPECT_NO_THROW(p->Validate());
  }
  EXPECT_EQ(c.lr, 3e-4);
  EXPECT_EQ(c.update_epochs, 10);
  EXPECT_EQ(c.ent_coef, 0.0);
  EXPECT_EQ(c.minibatch_size(), 200);
  EXPECT_TRUE(c.norm_obs && c.norm_reward);
  EXPECT_EQ(d.lr, 2.5e-4);
  EXPECT_EQ(d.update_epochs, 4);
  EXPECT_EQ(d.ent_coef, 0.01);
  EXPECT_EQ(d.minibatch_size(), 1750);
  EXPECT_FALSE(d.norm_obs || d.norm_reward);
}

// PointEnv's optimum walks straight to 0: −Σ_k max(|x0| − 0.1k, 0)², −0.68 on average over
// x0 ~ U(−1, 1); standing still scores −20 x0², −6.7 on average, and the initial policy (std 1,
// clipped) about as badly. 30k steps of CleanRL's continuous PPO get the mean of the last 50
// episodes above −1 (and the first 50 are below −4).
TEST(Ppo, ContinuousPolicyLearnsToReachTheOrigin) {
  PpoConfig c = PpoConfig::CleanRlContinuous();
  c.num_envs = 4;
  c.num_steps = 256;
  c.total_steps = 30 * 1024;
  c.num_minibatches = 16;
  PpoTrainer t(c, [](int) { return std::make_unique<testing::PointEnv>(); });
  TrainPpo(&t, {});
  const auto& eps = t.episodes();
  ASSERT_GT(eps.size(), 100u);
  double first = 0.0, last = 0.0;
  for (std::size_t i = 0; i < 50; ++i) first += eps[i].ret / 50;
  for (std::size_t i = eps.size() - 50; i < eps.size(); ++i) last += eps[i].ret / 50;
  EXPECT_LT(first, -4.0);
  EXPECT_GT(last, -1.0) << "first 50 episodes " << first;
}

}  // namespace
}  // namespace gtos::rl
