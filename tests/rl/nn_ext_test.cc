// The common/nn additions PPO needs: orthogonal init and gradient clipping by global norm.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/core/random.h"
#include "common/nn/grad_clip.h"
#include "common/nn/mlp.h"
#include "common/rl/policy.h"

namespace gtos::nn {
namespace {

// CleanRL's shapes: 4 → 64 → 64 → 2 with gains √2, √2, 0.01. A tall W (out ≥ in) has
// orthonormal columns (WᵀW = g² I), a wide one orthonormal rows (WWᵀ = g² I).
TEST(OrthogonalInit, WeightsAreScaledOrthogonalAndBiasesZero) {
  const MlpSpec spec{{4, 64, 64, 2}, Activation::kTanh};
  const ParamLayout layout(spec);
  std::vector<double> p(static_cast<std::size_t>(layout.size()), 7.0);
  const std::vector<double> gains{std::sqrt(2.0), std::sqrt(2.0), 0.01};
  Rng rng(3);
  InitOrthogonal<double>(spec, layout, gains, &rng, p);
  for (int l = 0; l < 3; ++l) {
    const int in = spec.sizes[static_cast<std::size_t>(l)], out = spec.sizes[static_cast<std::size_t>(l) + 1];
    const Eigen::Map<const Eigen::MatrixXd> w(p.data() + layout.weights(l), out, in);
    const double g2 = gains[static_cast<std::size_t>(l)] * gains[static_cast<std::size_t>(l)];
    const Eigen::MatrixXd gram = out >= in ? Eigen::MatrixXd(w.transpose() * w) : Eigen::MatrixXd(w * w.transpose());
    EXPECT_LT((gram - g2 * Eigen::MatrixXd::Identity(gram.rows(), gram.cols())).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, g2))
        << "layer " << l;
    // Not a permutation or identity: a random rotation spreads every column over many rows.
    EXPECT_GT((w.cwiseAbs().array() > 1e-3 * gains[static_cast<std::size_t>(l)]).count(), out * in / 2) << "layer " << l;
    for (int k = 0; k < out; ++k) EXPECT_EQ(p[static_cast<std::size_t>(layout.bias(l) + k)], 0.0);
  }
  // Padding is zeroed too (it started at 7).
  EXPECT_EQ(p[static_cast<std::size_t>(layout.weights(0) + 4 * 64)], 0.0);
  // Same seed, same weights; another seed, others.
  std::vector<double> q(p.size()), r(p.size());
  Rng a(3), b(4);
  InitOrthogonal<double>(spec, layout, gains, &a, q);
  InitOrthogonal<double>(spec, layout, gains, &b, r);
  EXPECT_EQ(p, q);
  EXPECT_NE(p, r);
}

TEST(OrthogonalInit, PolicyUsesCleanRlGainsAndZeroLogStd) {
  rl::PolicyShape shape;
  shape.kind = rl::PolicyKind::kContinuous;
  shape.obs_dim = 6;
  shape.head = 2;
  const rl::PolicyLayout layout(shape);
  std::vector<float> p(static_cast<std::size_t>(layout.size()), 1.0f);
  Rng rng(1);
  rl::InitPolicyParams(shape, layout, &rng, p);
  // Actor head (2 x 64, wide): rows of norm 0.01; critic head (1 x 64): norm 1.
  const Eigen::Map<const Eigen::MatrixXf> actor_head(p.data() + layout.actor().weights(2), 2, 64);
  const Eigen::Map<const Eigen::MatrixXf> critic_head(p.data() + layout.critic_offset() + layout.critic().weights(2), 1, 64);
  EXPECT_NEAR(actor_head.row(0).norm(), 0.01, 1e-6);
  EXPECT_NEAR(actor_head.row(1).norm(), 0.01, 1e-6);
  EXPECT_NEAR(actor_head.row(0).dot(actor_head.row(1)), 0.0, 1e-8);
  EXPECT_NEAR(critic_head.norm(), 1.0, 1e-6);
  // First actor layer (64 x 6, tall): columns of norm √2.
  const Eigen::Map<const Eigen::MatrixXf> first(p.data() + layout.actor().weights(0), 64, 6);
  EXPECT_NEAR(first.col(3).norm(), std::sqrt(2.0), 1e-5);
  EXPECT_EQ(p[static_cast<std::size_t>(layout.log_std_offset())], 0.0f);
  EXPECT_EQ(p[static_cast<std::size_t>(layout.log_std_offset() + 1)], 0.0f);
}

// torch.nn.utils.clip_grad_norm_: g = (3, 4, 0) has norm 5; max 1 scales it by 1/(5 + 1e-6).
TEST(GradClip, ScalesToTheMaxNormByHand) {
  std::vector<float> g{3.0f, 4.0f, 0.0f};
  EXPECT_DOUBLE_EQ(ClipGradNorm(g, 1.0), 5.0);
  const float c = static_cast<float>(1.0 / (5.0 + 1e-6));
  EXPECT_EQ(g[0], 3.0f * c);
  EXPECT_EQ(g[1], 4.0f * c);
  EXPECT_NEAR(g[0], 0.6f, 1e-6f);
  EXPECT_NEAR(g[1], 0.8f, 1e-6f);
  // Below the limit: unchanged (at the limit torch still scales by max/(norm + 1e-6) < 1).
  std::vector<float> h{0.3f, 0.4f};
  EXPECT_NEAR(ClipGradNorm(h, 1.0), 0.5, 1e-7);
  EXPECT_EQ(h[0], 0.3f);
  EXPECT_EQ(h[1], 0.4f);
  // Over all entries of a long vector: 400 entries of 0.1 have norm 2; max 0.5 → each 0.025.
  std::vector<float> k(400, 0.1f);
  EXPECT_NEAR(ClipGradNorm(k, 0.5), 2.0, 1e-6);
  EXPECT_NEAR(k[123], 0.025f, 5e-8f);  // 0.1f·0.5/(2 + 1e-6), 0.1f being 0.100000001
}

}  // namespace
}  // namespace gtos::nn
