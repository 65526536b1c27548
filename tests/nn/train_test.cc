// Training: the network fits a known nonlinear function of 40 inputs; a seed gives bitwise the
// same weights, whatever the thread count; the slice split equals the unsplit gradient; early
// stopping and restoring the best epoch; the standardizer.
#include "common/nn/train.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/core/random.h"
#include "common/nn/standardizer.h"

namespace gtos::nn {
namespace {

// y = sin(2 x0) + x1·x2 + tanh(x3 − x4) + 0.5|x5| + 0.05·Σ_{i≥6} x_i, x ~ U(−1, 1)^40.
Samples KnownFunction(int n, std::uint64_t seed) {
  Samples s;
  s.x.resize(40, n);
  s.y.resize(1, n);
  Rng rng(seed);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < 40; ++i) s.x(i, j) = static_cast<float>(rng.Uniform(-1.0, 1.0));
    double lin = 0;
    for (int i = 6; i < 40; ++i) lin += s.x(i, j);
    s.y(0, j) = static_cast<float>(std::sin(2 * s.x(0, j)) + s.x(1, j) * s.x(2, j) + std::tanh(s.x(3, j) - s.x(4, j)) +
                                   0.5 * std::abs(s.x(5, j)) + 0.05 * lin);
  }
  return s;
}

double Variance(const Samples& s) {
  const double mean = s.y.cast<double>().mean();
  return (s.y.cast<double>().array() - mean).square().mean();
}

TrainOptions FitOptions() {
  TrainOptions o;
  o.loss = LossKind::kL2;
  o.lr = 0.003;
  o.batch_size = 256;
  o.epochs = 40;
  return o;
}

TEST(TrainTest, ASelectorChoosesTheBestEpochAndEarlyStopping) {
  // A selector that prefers epoch 2 (scores 5, 1, 3, 4, 6, ...): the best epoch is 2, its
  // parameters are restored, and early stopping (patience 3) ends at epoch 5, although the
  // validation loss still falls.
  const Samples train = KnownFunction(512, 3), val = KnownFunction(256, 4);
  TrainOptions o = FitOptions();
  o.epochs = 20;
  o.early_stop_patience = 3;
  Trainer t(MlpSpec{{40, 16, 1}, Activation::kTanh}, o);
  t.InitParams();
  const double scores[] = {5, 1, 3, 4, 6, 7, 8, 9};
  int calls = 0;
  Eigen::VectorXf at_two;
  const TrainResult r = Train(train, val, &t, {}, [&](Trainer& tr) {
    if (++calls == 2) at_two = tr.params();
    return scores[calls - 1];
  });
  EXPECT_EQ(calls, 5);
  EXPECT_EQ(r.best_epoch, 2);
  EXPECT_EQ(r.best_select, 1.0);
  EXPECT_EQ(r.best_val_loss, r.history[1].val_loss);
  EXPECT_TRUE(r.early_stopped);
  ASSERT_EQ(r.history.size(), 5u);
  EXPECT_EQ(r.history[4].select, 6.0);
  EXPECT_TRUE(r.history[1].best && !r.history[2].best);
  EXPECT_LT(r.history[4].val_loss, r.history[1].val_loss);
  EXPECT_EQ(t.params(), at_two);
}

TEST(TrainTest, FitsAKnownNonlinearFunctionOfFortyInputs) {
  const Samples train = KnownFunction(20000, 1), val = KnownFunction(1000, 2);
  Trainer t(MlpSpec{{40, 256, 1}, Activation::kLeakyRelu}, FitOptions());
  t.InitParams();
  const double before = t.SumLoss(val) / static_cast<double>(val.size());
  const TrainResult r = Train(train, val, &t);
  const double mse = t.SumLoss(val) / static_cast<double>(val.size());
  // The held-out MSE is a small fraction of the target's variance (≈ 1.08): R² > 0.99
  // (measured: MSE 0.0033 after 40 epochs, 0.5 s on one core).
  EXPECT_LT(mse, 0.01 * Variance(val)) << "val MSE " << mse << " (before " << before << ")";
  EXPECT_LT(mse, 0.01 * before);
  EXPECT_EQ(mse, r.best_val_loss);  // the best epoch's parameters are restored
  EXPECT_EQ(static_cast<int>(r.history.size()), 40);
  EXPECT_EQ(r.steps, 40 * 79);  // ceil(20000 / 256) batches per epoch, the last one partial
}

std::vector<float> TrainTiny(std::uint64_t seed, int threads, int slices = 2) {
  const Samples train = KnownFunction(300, 3), val = KnownFunction(100, 4);
  TrainOptions o = FitOptions();
  o.epochs = 3;
  o.batch_size = 64;
  o.seed = seed;
  o.threads = threads;
  o.slices = slices;
  o.chunk = 16;
  Trainer t(MlpSpec{{40, 64, 1}, Activation::kLeakyRelu}, o);
  t.InitParams();
  Train(train, val, &t);
  return std::vector<float>(t.params().data(), t.params().data() + t.params().size());
}

TEST(TrainTest, SameSeedSameWeightsBitwiseForAnyThreadCount) {
  const std::vector<float> a = TrainTiny(9, 2);
  EXPECT_EQ(a, TrainTiny(9, 2));
  // Threads only run the fixed slices: one thread gives the same bits as two.
  EXPECT_EQ(a, TrainTiny(9, 1));
  EXPECT_NE(a, TrainTiny(10, 2));
  // The number of slices changes the summation order (documented): same seed, other bits.
  EXPECT_NE(a, TrainTiny(9, 1, 1));
}

TEST(TrainTest, SlicedGradientEqualsTheWholeBatchGradient) {
  const MlpSpec spec{{40, 32, 1}, Activation::kTanh};
  const Samples data = KnownFunction(50, 5);
  TrainOptions o;
  o.batch_size = 50;
  o.slices = 3;
  o.chunk = 8;
  Trainer t(spec, o);
  t.InitParams();
  std::vector<int> idx(50);
  for (int i = 0; i < 50; ++i) idx[static_cast<std::size_t>(i)] = 49 - i;
  const double loss = t.Gradient(data, idx);
  // Reference: one call over the reordered batch, in double.
  const ParamLayout layout(spec);
  Matrix<double> x(40, 50), y(1, 50);
  for (int j = 0; j < 50; ++j) {
    x.col(j) = data.x.col(49 - j).cast<double>();
    y(0, j) = data.y(0, 49 - j);
  }
  Workspace<double> ws(spec, 50);
  Vector<double> p = t.params().cast<double>(), g(layout.size());
  const double want = LossAndGradient<double>(spec, layout, p.data(), x, y.data(), 50, LossKind::kL1, 1.0 / 50, g.data(), &ws);
  EXPECT_NEAR(loss, want, 1e-5 * want);
  EXPECT_LT((t.grad().cast<double>() - g).cwiseAbs().maxCoeff(), 1e-5 * g.cwiseAbs().maxCoeff());
}

TEST(TrainTest, EarlyStoppingAndRestoringTheBestEpoch) {
  // Validation targets are the negated training targets: fitting the training set makes the
  // validation loss worse, so the best epoch is early and training stops 4 epochs after it.
  const Samples train = KnownFunction(400, 6);
  Samples val = KnownFunction(200, 7);
  val.y = -val.y;
  TrainOptions o = FitOptions();
  o.epochs = 200;
  o.early_stop_patience = 4;
  Trainer t(MlpSpec{{40, 64, 1}, Activation::kLeakyRelu}, o);
  t.InitParams();
  const TrainResult r = Train(train, val, &t);
  ASSERT_TRUE(r.early_stopped);
  EXPECT_EQ(static_cast<int>(r.history.size()), r.best_epoch + 4);
  EXPECT_LT(r.history.size(), 200u);
  EXPECT_TRUE(r.history[static_cast<std::size_t>(r.best_epoch - 1)].best);
  EXPECT_EQ(t.SumLoss(val) / static_cast<double>(val.size()), r.best_val_loss);
  // The learning rate recorded per epoch follows the scheduler (no reduction within 4 bad epochs).
  EXPECT_EQ(r.history.back().lr, o.lr);
}

TEST(StandardizerTest, MeanStdFromTheGivenRowsAndConstantColumns) {
  // 3 features, rows 0..3; column 2 is constant; row 3 is left out of the fit.
  const std::vector<float> x = {1, 10, 5, 3, 20, 5, 5, 30, 5, 1000, 1000, 1000};
  const std::vector<int> rows = {0, 1, 2};
  const Standardizer s = Standardizer::Fit(x, 3, rows);
  EXPECT_FLOAT_EQ(s.mean[0], 3.0f);
  EXPECT_FLOAT_EQ(s.scale[0], static_cast<float>(std::sqrt(8.0 / 3.0)));  // population std
  EXPECT_FLOAT_EQ(s.mean[1], 20.0f);
  EXPECT_EQ(s.scale[2], 1.0f);
  float out[3];
  s.Apply(x.data() + 3, out);
  EXPECT_FLOAT_EQ(out[0], 0.0f);
  EXPECT_FLOAT_EQ(out[1], 0.0f);
  EXPECT_FLOAT_EQ(out[2], 0.0f);
}

}  // namespace
}  // namespace gtos::nn
