// Gradients against central finite differences in double: the Gaussian log-probability and
// entropy, the categorical ones, PPO's clipped surrogate and clipped value loss in each of their
// regimes (inside the clip range, clipped with no gradient, clipped but the unclipped term
// larger), and the MLP backward pass for a caller's output gradient.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "common/core/random.h"
#include "common/nn/distributions.h"
#include "common/nn/mlp.h"
#include "common/rl/ppo_loss.h"

namespace gtos::rl {
namespace {

constexpr double kH = 1e-6;

double Fd(const std::function<double(const std::vector<double>&)>& f, std::vector<double> x, int i) {
  const double x0 = x[static_cast<std::size_t>(i)];
  x[static_cast<std::size_t>(i)] = x0 + kH;
  const double up = f(x);
  x[static_cast<std::size_t>(i)] = x0 - kH;
  const double down = f(x);
  return (up - down) / (2 * kH);
}

void ExpectGrad(double analytic, double numeric, const char* what, int i) {
  EXPECT_NEAR(analytic, numeric, 1e-7 * std::max(1.0, std::fabs(numeric))) << what << " " << i;
}

TEST(Distributions, GaussianLogProbAndEntropyGradients) {
  const std::vector<double> a{0.3, -1.2, 2.0};
  const std::vector<double> x0{0.1, -0.5, 1.0, /*log_std*/ -0.3, 0.2, 0.5};
  auto logp = [&](const std::vector<double>& x) { return nn::GaussianLogProb(a.data(), x.data(), x.data() + 3, 3); };
  std::vector<double> g(6, 0.0);
  nn::GaussianLogProbGrad(a.data(), x0.data(), x0.data() + 3, 3, 1.0, g.data(), g.data() + 3);
  for (int i = 0; i < 6; ++i) ExpectGrad(g[i], Fd(logp, x0, i), "log p", i);
  // A value worked out by hand: N(0.3; 0.1, e^{-0.6}) = −0.04/(2e^{-0.6}) + 0.3 − 0.9189...
  EXPECT_NEAR(nn::GaussianLogProb(a.data(), x0.data(), x0.data() + 3, 1), -0.02 * std::exp(0.6) + 0.3 - 0.918938533204673,
              1e-14);
  auto ent = [&](const std::vector<double>& x) { return nn::GaussianEntropy(x.data() + 3, 3); };
  for (int i = 3; i < 6; ++i) ExpectGrad(1.0, Fd(ent, x0, i), "entropy", i);
  EXPECT_NEAR(ent(x0), 3 * (0.5 + 0.918938533204673) + 0.4, 1e-14);
}

TEST(Distributions, CategoricalLogProbAndEntropyGradients) {
  const std::vector<double> z0{0.5, -1.0, 2.0, 0.1};
  const int action = 2;
  const double c = 0.7;  // d/dz of log p_a + c·H
  auto f = [&](const std::vector<double>& z) {
    std::vector<double> lp(4);
    nn::LogSoftmax(z.data(), 4, lp.data());
    return lp[action] + c * nn::CategoricalEntropy(lp.data(), 4);
  };
  std::vector<double> lp(4), g(4, 0.0);
  nn::LogSoftmax(z0.data(), 4, lp.data());
  nn::CategoricalGrad(lp.data(), 4, action, 1.0, c, nn::CategoricalEntropy(lp.data(), 4), g.data());
  for (int i = 0; i < 4; ++i) ExpectGrad(g[i], Fd(f, z0, i), "categorical", i);
  // Uniform logits: entropy log n.
  const std::vector<double> u{3, 3, 3, 3};
  nn::LogSoftmax(u.data(), 4, lp.data());
  EXPECT_NEAR(nn::CategoricalEntropy(lp.data(), 4), std::log(4.0), 1e-15);
}

// The whole per-sample PPO loss L = pg − c_ent·H + c_vf·v as a function of the outputs.
struct Case {
  double logp_shift;  // new log π − old log π at the evaluation point
  double adv;
  double value, ret, old_value;
  const char* name;
};

const Case kCases[] = {
    {0.10, 1.3, 0.5, 1.0, 0.45, "ratio inside, value inside"},
    {0.60, 1.3, 0.5, 1.0, 0.0, "ratio above 1+eps with A>0 (clipped, no policy gradient), value clipped"},
    {0.60, -0.8, 2.0, 1.0, 2.5, "ratio above 1+eps with A<0 (unclipped larger), value clipped the other way"},
    {-0.50, 0.9, -1.0, 0.2, -0.5, "ratio below 1-eps with A>0 (unclipped larger)"},
    {-0.50, -0.9, 0.3, 0.2, 0.31, "ratio below 1-eps with A<0 (clipped)"},
};

TEST(PpoLoss, DiscreteGradientsMatchFiniteDifferences) {
  const PpoLossCoefs coefs{0.2, 0.5, 0.01, true};
  const double w = 0.25;
  const int n = 3, action = 1;
  for (const Case& c : kCases) {
    const std::vector<double> z0{0.2, -0.4, 0.9};
    std::vector<double> lp(3);
    nn::LogSoftmax(z0.data(), n, lp.data());
    const double old_logp = lp[action] - c.logp_shift;
    // x = logits..., value
    std::vector<double> x0 = z0;
    x0.push_back(c.value);
    auto loss = [&](const std::vector<double>& x) {
      std::vector<double> head(x.begin(), x.begin() + n), scratch(3);
      double v = x[3];
      const SampleTerms t = DiscreteSampleLoss<double>(head.data(), n, action, old_logp, c.adv, &v, c.ret, c.old_value, coefs, w,
                                                       scratch.data());
      return w * (t.pg - coefs.ent_coef * t.entropy + coefs.vf_coef * t.v);
    };
    std::vector<double> head = z0, scratch(3);
    double v = c.value;
    const SampleTerms t = DiscreteSampleLoss<double>(head.data(), n, action, old_logp, c.adv, &v, c.ret, c.old_value, coefs, w,
                                                     scratch.data());
    EXPECT_NEAR(t.ratio, std::exp(c.logp_shift), 1e-12) << c.name;
    for (int i = 0; i < n; ++i) ExpectGrad(head[i], Fd(loss, x0, i), c.name, i);
    ExpectGrad(v, Fd(loss, x0, 3), c.name, 3);
  }
}

TEST(PpoLoss, GaussianGradientsMatchFiniteDifferences) {
  for (bool clip_v : {true, false}) {
    const PpoLossCoefs coefs{0.2, 0.5, 0.003, clip_v};
    const double w = 1.0 / 64;
    const std::vector<double> a{0.4, -0.2};
    for (const Case& c : kCases) {
      const std::vector<double> mean0{0.1, 0.3}, ls0{-0.4, 0.2};
      const double old_logp = nn::GaussianLogProb(a.data(), mean0.data(), ls0.data(), 2) - c.logp_shift;
      std::vector<double> x0{mean0[0], mean0[1], ls0[0], ls0[1], c.value};
      auto loss = [&](const std::vector<double>& x) {
        std::vector<double> m(x.begin(), x.begin() + 2), ls(x.begin() + 2, x.begin() + 4), dls(2, 0.0);
        double v = x[4];
        const SampleTerms t =
            GaussianSampleLoss<double>(m.data(), ls.data(), dls.data(), 2, a.data(), old_logp, c.adv, &v, c.ret, c.old_value, coefs, w);
        return w * (t.pg - coefs.ent_coef * t.entropy + coefs.vf_coef * t.v);
      };
      std::vector<double> m = mean0, dls(2, 0.0);
      double v = c.value;
      GaussianSampleLoss<double>(m.data(), ls0.data(), dls.data(), 2, a.data(), old_logp, c.adv, &v, c.ret, c.old_value, coefs, w);
      for (int i = 0; i < 2; ++i) ExpectGrad(m[i], Fd(loss, x0, i), c.name, i);
      for (int i = 0; i < 2; ++i) ExpectGrad(dls[i], Fd(loss, x0, 2 + i), c.name, 2 + i);
      ExpectGrad(v, Fd(loss, x0, 4), c.name, 4);
    }
  }
}

// The clipped surrogate's value and slope by hand: ratio e^0.6 = 1.822 > 1.2 with A = 1.3: the
// loss is −1.3·1.2 and flat; with A = −0.8 it is 0.8·e^0.6 with slope 0.8·e^0.6 in log π.
TEST(PpoLoss, ClippedSurrogateByHand) {
  SampleTerms t;
  double d = 0.0;
  EXPECT_NEAR(detail::Surrogate(0.6, 0.0, 1.3, 0.2, &d, &t), -1.3 * 1.2, 1e-12);
  EXPECT_EQ(d, 0.0);
  EXPECT_NEAR(detail::Surrogate(0.6, 0.0, -0.8, 0.2, &d, &t), 0.8 * std::exp(0.6), 1e-12);
  EXPECT_NEAR(d, 0.8 * std::exp(0.6), 1e-12);
  // Inside the range both terms are equal (torch splits the gradient): slope −A·ratio.
  EXPECT_NEAR(detail::Surrogate(0.1, 0.0, 2.0, 0.2, &d, &t), -2.0 * std::exp(0.1), 1e-12);
  EXPECT_NEAR(d, -2.0 * std::exp(0.1), 1e-12);
}

// BackwardChunk for a caller's loss Σ c_ij out_ij (3 → 5 → 4 → 2, tanh).
TEST(MlpBackward, CallerOutputGradientMatchesFiniteDifferences) {
  const nn::MlpSpec spec{{3, 5, 4, 2}, nn::Activation::kTanh};
  const nn::ParamLayout layout(spec);
  Eigen::VectorXd params(layout.size());
  Rng rng(7);
  nn::InitPytorchDefault<double>(spec, layout, &rng, std::span<double>(params.data(), params.size()));
  nn::Matrix<double> x(3, 6);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = rng.Uniform(-1, 1);
  nn::Matrix<double> c(2, 6);
  for (Eigen::Index i = 0; i < c.size(); ++i) c.data()[i] = rng.Uniform(-1, 1);
  nn::Workspace<double> ws(spec, 6);
  auto loss = [&](const Eigen::VectorXd& p) {
    nn::ForwardChunk<double>(spec, layout, p.data(), x, 0, 6, &ws);
    return (ws.act.back().leftCols(6).array() * c.array()).sum();
  };
  nn::ForwardChunk<double>(spec, layout, params.data(), x, 0, 6, &ws);
  ws.act.back().leftCols(6) = c;
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(layout.size());
  nn::BackwardChunk<double>(spec, layout, params.data(), x, 0, 6, grad.data(), &ws);
  for (int l = 0; l < spec.num_layers(); ++l) {
    const Eigen::Index n = spec.sizes[static_cast<std::size_t>(l)] * spec.sizes[static_cast<std::size_t>(l) + 1];
    for (Eigen::Index k = 0; k < n + spec.sizes[static_cast<std::size_t>(l) + 1]; ++k) {
      const Eigen::Index i = k < n ? layout.weights(l) + k : layout.bias(l) + (k - n);
      Eigen::VectorXd p = params;
      p[i] += kH;
      const double up = loss(p);
      p[i] -= 2 * kH;
      const double down = loss(p);
      ExpectGrad(grad[i], (up - down) / (2 * kH), "param", static_cast<int>(i));
    }
  }
}

}  // namespace
}  // namespace gtos::rl
