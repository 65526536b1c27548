// The MLP's math: a forward pass by hand, PyTorch's default init, and the analytic gradient
// against central differences (in double: the same templated code the float path runs) for
// every activation, both losses, a multi-output hidden layer and the single-output layer.
#include "common/nn/mlp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <span>

#include "common/core/error.h"
#include "common/core/random.h"

namespace gtos::nn {
namespace {

template <class S>
Matrix<S> RandomMatrix(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed, double scale = 1.0) {
  Rng rng(seed);
  Matrix<S> m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j) {
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = S(scale * rng.Uniform(-1.0, 1.0));
  }
  return m;
}

template <class S>
Vector<S> InitParams(const MlpSpec& spec, std::uint64_t seed) {
  const ParamLayout layout(spec);
  Vector<S> p(layout.size());
  Rng rng(seed);
  InitPytorchDefault<S>(spec, layout, &rng, std::span<S>(p.data(), p.size()));
  return p;
}

TEST(MlpTest, ForwardByHand) {
  // 2 → 2 → 1, leaky ReLU: z1 = W1 x + b1 = (1·1 − 1·2 + 0, 0.5·1 + 2·2 − 1) = (−1, 3.5),
  // a1 = (−0.01, 3.5), out = 1·(−0.01) − 2·3.5 + 0.5 = −6.51.
  MlpSpec spec{{2, 2, 1}, Activation::kLeakyRelu};
  const ParamLayout layout(spec);
  Vector<double> p = Vector<double>::Zero(layout.size());
  Eigen::Map<Matrix<double>>(p.data() + layout.weights(0), 2, 2) << 1, -1, 0.5, 2;
  p.segment(layout.bias(0), 2) << 0, -1;
  p.segment(layout.weights(1), 2) << 1, -2;
  p(layout.bias(1)) = 0.5;
  Matrix<double> x(2, 1);
  x << 1, 2;
  Workspace<double> ws(spec, 4);
  Matrix<double> out;
  Forward(spec, layout, p.data(), x, &out, &ws);
  EXPECT_NEAR(out(0, 0), -6.51, 1e-12);
  spec.activation = Activation::kRelu;  // a1 = (0, 3.5)
  Forward(spec, layout, p.data(), x, &out, &ws);
  EXPECT_NEAR(out(0, 0), -6.5, 1e-12);
  spec.activation = Activation::kTanh;
  Forward(spec, layout, p.data(), x, &out, &ws);
  EXPECT_NEAR(out(0, 0), std::tanh(-1.0) - 2 * std::tanh(3.5) + 0.5, 1e-12);
  // Loss value: L1 of a target 0.49 → 6.5 + 0.49 = 6.99 (summed), L2 its square.
  spec.activation = Activation::kRelu;
  Vector<double> g(layout.size());
  const double y = 0.49;
  EXPECT_NEAR(LossAndGradient(spec, layout, p.data(), x, &y, 1, LossKind::kL1, 1.0, g.data(), &ws), 6.99, 1e-12);
  EXPECT_NEAR(LossAndGradient(spec, layout, p.data(), x, &y, 1, LossKind::kL2, 1.0, g.data(), &ws), 6.99 * 6.99,
              1e-10);
  // dL2/db2 = 2·e = 2·(−6.99).
  EXPECT_NEAR(g(layout.bias(1)), -13.98, 1e-12);
}

TEST(MlpTest, PytorchDefaultInitBounds) {
  const MlpSpec spec{{40, 2048, 1}, Activation::kLeakyRelu};
  const ParamLayout layout(spec);
  EXPECT_EQ(layout.num_values(), 40 * 2048 + 2048 + 2048 + 1);
  EXPECT_EQ(layout.weights(0) % ParamLayout::kAlign, 0);
  EXPECT_EQ(layout.bias(1) % ParamLayout::kAlign, 0);
  const Vector<float> p = InitParams<float>(spec, 7);
  const float b0 = static_cast<float>(1.0 / std::sqrt(40.0)), b1 = static_cast<float>(1.0 / std::sqrt(2048.0));
  const auto w0 = p.segment(layout.weights(0), 40 * 2048).array();
  EXPECT_LE(w0.abs().maxCoeff(), b0);
  EXPECT_GT(w0.abs().maxCoeff(), 0.99f * b0);
  // U(−b, b): mean 0, variance b²/3.
  EXPECT_NEAR(w0.mean(), 0.0, 0.01 * b0);
  EXPECT_NEAR((w0 * w0).mean(), b0 * b0 / 3.0, 0.02 * b0 * b0);
  EXPECT_LE(p.segment(layout.bias(0), 2048).array().abs().maxCoeff(), b0);
  EXPECT_LE(p.segment(layout.weights(1), 2048).array().abs().maxCoeff(), b1);
  EXPECT_LE(std::abs(p(layout.bias(1))), b1);
  EXPECT_EQ(p, InitParams<float>(spec, 7));
  EXPECT_NE(p, InitParams<float>(spec, 8));
}

TEST(MlpTest, ParseNamesAndValidate) {
  EXPECT_EQ(ParseActivation("tanh", "x"), Activation::kTanh);
  EXPECT_EQ(ParseLoss("l2", "x"), LossKind::kL2);
  EXPECT_THROW(ParseActivation("sigmoid", "cfg"), Error);
  EXPECT_THROW(ParseLoss("huber", "cfg"), Error);
  EXPECT_THROW((MlpSpec{{40}, Activation::kRelu}.Validate()), Error);
  EXPECT_THROW((MlpSpec{{40, 0, 1}, Activation::kRelu}.Validate()), Error);
}

struct GradCase {
  Activation activation;
  LossKind loss;
  std::vector<int> sizes;
};

class GradientCheck : public ::testing::TestWithParam<GradCase> {};

// Central differences in double against LossAndGradient, for every parameter, with the batch
// cut into chunks of 3 (so the accumulation over chunks is checked too).
TEST_P(GradientCheck, AnalyticMatchesCentralDifferences) {
  const GradCase c = GetParam();
  const MlpSpec spec{c.sizes, c.activation};
  const ParamLayout layout(spec);
  const int n = 7;
  Vector<double> p = InitParams<double>(spec, 11);
  const Matrix<double> x = RandomMatrix<double>(spec.inputs(), n, 12, 2.0);
  const Matrix<double> y = RandomMatrix<double>(spec.outputs(), n, 13);
  Workspace<double> ws(spec, 3);
  const double scale = 1.0 / (n * spec.outputs());
  Vector<double> grad(layout.size()), scratch(layout.size());
  LossAndGradient(spec, layout, p.data(), x, y.data(), n, c.loss, scale, grad.data(), &ws);
  auto loss = [&](const Vector<double>& q) {
    return scale * LossAndGradient(spec, layout, q.data(), x, y.data(), n, c.loss, scale, scratch.data(), &ws);
  };
  const double h = 1e-6;
  int checked = 0;
  for (int l = 0; l < spec.num_layers(); ++l) {
    const Eigen::Index count = static_cast<Eigen::Index>(spec.sizes[l]) * spec.sizes[l + 1];
    for (Eigen::Index k : {layout.weights(l), layout.bias(l)}) {
      const Eigen::Index len = k == layout.weights(l) ? count : spec.sizes[l + 1];
      for (Eigen::Index i = k; i < k + len; ++i) {
        Vector<double> q = p;
        q(i) = p(i) + h;
        const double up = loss(q);
        q(i) = p(i) - h;
        const double down = loss(q);
        const double numeric = (up - down) / (2 * h);
        // Round-off of the differences is ~1e-16 / h = 1e-10; truncation O(h²).
        const double err = std::abs(numeric - grad(i));
        EXPECT_LT(err, 1e-8 + 1e-6 * std::abs(grad(i)))
            << "parameter " << i << ": analytic " << grad(i) << ", numeric " << numeric;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, layout.num_values());
  EXPECT_GT(grad.cwiseAbs().maxCoeff(), 1e-3);  // not trivially zero
  // Padding gets no gradient.
  Eigen::Index values = 0;
  for (Eigen::Index i = 0; i < layout.size(); ++i) values += grad(i) != 0.0;
  EXPECT_LE(values, layout.num_values());
  // The float instantiation computes the same gradient to float precision.
  const Vector<float> pf = p.cast<float>();
  const Matrix<float> xf = x.cast<float>(), yf = y.cast<float>();
  Workspace<float> wsf(spec, 4);
  Vector<float> gf(layout.size());
  LossAndGradient<float>(spec, layout, pf.data(), xf, yf.data(), n, c.loss, static_cast<float>(scale), gf.data(), &wsf);
  EXPECT_LT((gf.cast<double>() - grad).cwiseAbs().maxCoeff(), 1e-4 * (1.0 + grad.cwiseAbs().maxCoeff()));
}

INSTANTIATE_TEST_SUITE_P(
    AllLayersAndLosses, GradientCheck,
    ::testing::Values(GradCase{Activation::kLeakyRelu, LossKind::kL1, {5, 8, 1}},
                      GradCase{Activation::kLeakyRelu, LossKind::kL2, {5, 8, 1}},
                      GradCase{Activation::kRelu, LossKind::kL1, {5, 8, 1}},
                      GradCase{Activation::kTanh, LossKind::kL2, {5, 8, 1}},
                      GradCase{Activation::kLinear, LossKind::kL1, {5, 8, 1}},
                      // Two hidden layers and several outputs: the general Wᵀδ path.
                      GradCase{Activation::kLeakyRelu, LossKind::kL1, {5, 7, 6, 3}},
                      GradCase{Activation::kRelu, LossKind::kL2, {5, 7, 6, 3}},
                      GradCase{Activation::kTanh, LossKind::kL1, {5, 7, 6, 3}},
                      GradCase{Activation::kLinear, LossKind::kL2, {5, 7, 6, 3}}));

}  // namespace
}  // namespace gtos::nn
