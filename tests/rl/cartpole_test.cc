// CartPole-v1 against Euler steps of gymnasium's equations worked out by hand.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "common/rl/cartpole.h"

namespace gtos::rl {
namespace {

// From s = (0.01, −0.02, 0.03, 0.04) pushing right (F = +10 N):
//   temp   = (10 + 0.05·0.04²·sin 0.03)/1.1                       = 9.0909112...
//   θ̈      = (9.8 sin 0.03 − cos 0.03 · temp)/(0.5(4/3 − 0.1 cos² 0.03/1.1)) = −14.1534...
//   ẍ      = temp − 0.05 θ̈ cos 0.03/1.1                           = 9.7339...
//   x' = x + τẋ = 0.0096,  ẋ' = ẋ + τẍ = 0.174679...,  θ' = θ + τθ̇ = 0.0308,  θ̇' = θ̇ + τθ̈ = −0.243068...
// (positions advance with the old velocities: explicit Euler). Then pushing left.
TEST(CartPole, EulerStepsMatchHandComputedValues) {
  CartPole env;
  env.SetState({0.01, -0.02, 0.03, 0.04});
  std::vector<float> obs(4);
  const StepResult r = env.Step(1, {}, obs);
  const double temp = (10.0 + 0.05 * (0.04 * 0.04) * std::sin(0.03)) / 1.1;
  const double th_acc = (9.8 * std::sin(0.03) - std::cos(0.03) * temp) /
                        (0.5 * (4.0 / 3.0 - 0.1 * (std::cos(0.03) * std::cos(0.03)) / 1.1));
  const double x_acc = temp - 0.05 * th_acc * std::cos(0.03) / 1.1;
  EXPECT_NEAR(th_acc, -14.15343589800, 1e-9);
  EXPECT_NEAR(x_acc, 9.73395978738, 1e-9);
  const std::array<double, 4> want{0.009600000000000001, 0.17467919574755525, 0.030799999999999998, -0.2430687179600081};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(env.state()[static_cast<std::size_t>(i)], want[static_cast<std::size_t>(i)]) << i;
    EXPECT_EQ(obs[static_cast<std::size_t>(i)], static_cast<float>(want[static_cast<std::size_t>(i)])) << i;
  }
  EXPECT_EQ(r.reward, 1.0);
  EXPECT_FALSE(r.terminated);
  EXPECT_FALSE(r.truncated);
  env.Step(0, {}, obs);
  const std::array<double, 4> want2{0.013093583914951107, -0.020868848948191993, 0.025938625640799837, 0.0591679999394166};
  for (int i = 0; i < 4; ++i) EXPECT_EQ(env.state()[static_cast<std::size_t>(i)], want2[static_cast<std::size_t>(i)]) << i;
}

TEST(CartPole, TerminatesBeyondTwelveDegreesAndTwoPointFourMetres) {
  CartPole env;
  std::vector<float> obs(4);
  // θ = 0.2094 < 12° = 0.20944 rad, θ̇ = 0.1: one step moves it to 0.2114 > 12°.
  env.SetState({0.0, 0.0, 0.2094, 0.1});
  StepResult r = env.Step(1, {}, obs);
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(r.reward, 1.0);  // the terminating step is rewarded too
  env.SetState({2.39, 1.0, 0.0, 0.0});  // x' = 2.41
  EXPECT_TRUE(env.Step(0, {}, obs).terminated);
  env.SetState({-2.39, -0.4, 0.0, 0.0});  // x' = −2.398: still inside
  EXPECT_FALSE(env.Step(1, {}, obs).terminated);
  EXPECT_NEAR(CartPole::kThetaThreshold, 0.20943951023931953, 1e-17);
}

TEST(CartPole, TruncatesAtFiveHundredStepsAndResetsUniformly) {
  CartPole env;
  env.Seed(5);
  std::vector<float> obs(4);
  env.Reset(obs);
  for (float v : obs) {
    EXPECT_GE(v, -0.05f);
    EXPECT_LT(v, 0.05f);
  }
  env.SetState({0, 0, 0, 0}, 498);
  EXPECT_FALSE(env.Step(1, {}, obs).truncated);  // step 499
  env.SetState({0, 0, 0, 0}, 499);
  EXPECT_TRUE(env.Step(1, {}, obs).truncated);  // step 500
  // Seeding decides the resets.
  CartPole a, b;
  a.Seed(9);
  b.Seed(9);
  std::vector<float> oa(4), ob(4);
  a.Reset(oa);
  b.Reset(ob);
  EXPECT_EQ(oa, ob);
  a.Reset(oa);
  EXPECT_NE(oa, ob);
}

}  // namespace
}  // namespace gtos::rl
