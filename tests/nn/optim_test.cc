// Adam and ReduceLROnPlateau step by step against hand-computed values (PyTorch semantics).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/nn/adam.h"
#include "common/nn/plateau.h"

namespace gtos::nn {
namespace {

TEST(AdamTest, ThreeStepsOnAScalarByHand) {
  // lr 0.1, β = (0.9, 0.999), ε = 1e-8, p0 = 1, gradients 0.5, −0.25, 1.0. By hand (double):
  //   t=1: m = 0.05,  v = 2.5e-4,     p = 1 − (0.1/0.1)·0.05/(√2.5e-4/√1e-3 + 1e-8) = 0.900000002
  //   t=2: m = 0.02,  v = 3.1225e-4,  p = 0.8733662987078463
  //   t=3: m = 0.118, v = 1.31193775e-3, p = 0.8075551396770898
  Adam adam(1, AdamOptions{});
  std::vector<float> p{1.0f};
  const float grads[3] = {0.5f, -0.25f, 1.0f};
  const double want_m[3] = {0.05, 0.02, 0.118};
  const double want_v[3] = {2.5e-4, 3.1225e-4, 1.31193775e-3};
  const double want_p[3] = {0.900000002, 0.8733662987078463, 0.8075551396770898};
  for (int t = 0; t < 3; ++t) {
    adam.Step(p, std::span<const float>(&grads[t], 1), 0.1);
    EXPECT_EQ(adam.steps(), t + 1);
    EXPECT_NEAR(adam.exp_avg()(0), want_m[t], 1e-8) << "step " << t + 1;
    EXPECT_NEAR(adam.exp_avg_sq()(0), want_v[t], 1e-10) << "step " << t + 1;
    EXPECT_NEAR(p[0], want_p[t], 2e-7) << "step " << t + 1;  // float32 parameters
  }
}

TEST(AdamTest, WeightDecayAddsLambdaTimesParamToTheGradientByHand) {
  // torch.optim.Adam(weight_decay=0.1): g ← g + 0.1·p before the moments. lr 0.1, p0 = 1,
  // gradients 0.5, −0.25. By hand (double):
  //   t=1: g' = 0.6,   m = 0.06,  v = 3.6e-4,        p = 1 − 0.06/(0.6 + 1e-8) = 0.9000000016666666
  //   t=2: g' = −0.16, m = 0.038, v = 3.8524e-4,     p = 0.8544413674617625
  Adam adam(1, AdamOptions{0.9, 0.999, 1e-8, 0.1});
  std::vector<float> p{1.0f};
  const float grads[2] = {0.5f, -0.25f};
  const double want_m[2] = {0.06, 0.038};
  const double want_v[2] = {3.6e-4, 3.8524e-4};
  const double want_p[2] = {0.9000000016666666, 0.8544413674617625};
  for (int t = 0; t < 2; ++t) {
    adam.Step(p, std::span<const float>(&grads[t], 1), 0.1);
    EXPECT_NEAR(adam.exp_avg()(0), want_m[t], 1e-8) << "step " << t + 1;
    EXPECT_NEAR(adam.exp_avg_sq()(0), want_v[t], 1e-10) << "step " << t + 1;
    EXPECT_NEAR(p[0], want_p[t], 2e-7) << "step " << t + 1;
  }
  // λ = 0 is bitwise the plain step.
  Adam plain(1, AdamOptions{}), zero(1, AdamOptions{0.9, 0.999, 1e-8, 0.0});
  std::vector<float> a{0.3f}, b{0.3f};
  for (int t = 0; t < 2; ++t) {
    plain.Step(a, std::span<const float>(&grads[t], 1), 0.1);
    zero.Step(b, std::span<const float>(&grads[t], 1), 0.1);
  }
  EXPECT_EQ(a[0], b[0]);
}

TEST(AdamTest, FirstStepMovesEveryParameterByLrTimesSign) {
  // Bias correction makes m̂/√v̂ = g/|g| at t = 1, whatever the gradient's scale.
  Adam adam(4, AdamOptions{});
  std::vector<float> p{0, 0, 0, 0};
  const std::vector<float> g{1e-3f, -5.0f, 200.0f, 0.0f};
  adam.Step(p, g, 0.01);
  EXPECT_NEAR(p[0], -0.01, 1e-7);
  EXPECT_NEAR(p[1], 0.01, 1e-7);
  EXPECT_NEAR(p[2], -0.01, 1e-7);
  EXPECT_EQ(p[3], 0.0f);  // zero gradient: m = 0, no move
}

TEST(PlateauTest, PaperDefaultsReduceOnTheEleventhBadEpoch) {
  ReduceLrOnPlateau s(PlateauOptions{}, 0.005);
  EXPECT_EQ(s.Step(1.0), 0.005);  // first metric: improvement over +inf
  EXPECT_EQ(s.best(), 1.0);
  // 0.99995 is not below best·(1 − 1e-4) = 0.9999: a bad epoch, and best stays 1.
  for (int k = 1; k <= 10; ++k) {
    EXPECT_EQ(s.Step(0.99995), 0.005) << k;
    EXPECT_EQ(s.num_bad_epochs(), k);
    EXPECT_EQ(s.best(), 1.0);
  }
  EXPECT_DOUBLE_EQ(s.Step(0.99995), 0.0005);  // the 11th: num_bad > patience
  EXPECT_EQ(s.num_bad_epochs(), 0);
  // 0.9998 < 0.9999: an improvement, resets the count.
  EXPECT_DOUBLE_EQ(s.Step(0.9998), 0.0005);
  EXPECT_EQ(s.best(), 0.9998);
  EXPECT_EQ(s.num_bad_epochs(), 0);
  EXPECT_EQ(s.last_epoch(), 13);
  // A NaN metric is never an improvement.
  s.Step(std::nan(""));
  EXPECT_EQ(s.num_bad_epochs(), 1);
}

TEST(PlateauTest, CooldownSequenceByHand) {
  // patience 1, cooldown 2, factor 0.5, from lr 1 with metrics 5, 6, 6, 6, 6, 6, 6:
  //  e1 best 5; e2 bad 1; e3 bad 2 > 1 → 0.5, cooldown 2; e4, e5 in cooldown (bad reset to 0);
  //  e6 bad 1; e7 bad 2 → 0.25.
  PlateauOptions o;
  o.patience = 1;
  o.cooldown = 2;
  o.factor = 0.5;
  ReduceLrOnPlateau s(o, 1.0);
  const double want[] = {1, 1, 0.5, 0.5, 0.5, 0.5, 0.25};
  const double metrics[] = {5, 6, 6, 6, 6, 6, 6};
  for (int e = 0; e < 7; ++e) EXPECT_EQ(s.Step(metrics[e]), want[e]) << "epoch " << e + 1;
}

TEST(PlateauTest, AbsoluteThresholdMinLrAndEps) {
  PlateauOptions o;
  o.relative = false;
  o.threshold = 0.1;
  o.patience = 0;
  o.min_lr = 0.02;
  ReduceLrOnPlateau s(o, 1.0);
  s.Step(1.0);
  EXPECT_FALSE(s.IsBetter(0.95));  // needs < 1 − 0.1
  EXPECT_TRUE(s.IsBetter(0.85));
  EXPECT_DOUBLE_EQ(s.Step(0.95), 0.1);   // patience 0: every bad epoch reduces
  EXPECT_DOUBLE_EQ(s.Step(0.95), 0.02);  // max(0.01, min_lr)
  EXPECT_DOUBLE_EQ(s.Step(0.95), 0.02);
  // A reduction smaller than eps (1e-8) is skipped: 1e-8 → 1e-9 changes by 9e-9.
  PlateauOptions tiny;
  tiny.patience = 0;
  ReduceLrOnPlateau t(tiny, 1e-8);
  t.Step(1.0);
  EXPECT_EQ(t.Step(2.0), 1e-8);
}

}  // namespace
}  // namespace gtos::nn
