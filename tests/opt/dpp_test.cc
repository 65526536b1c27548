#include "common/opt/dpp.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <map>
#include <set>

#include "common/core/error.h"

namespace gtos::opt {
namespace {

// docs/algorithms.md#k-dpp-sampling golden example: x = (0,0), (0.1,0), (0.2,0), (1,0), (2,0), σ =
// 0.5.
Eigen::MatrixXd GoldenPoints() {
  Eigen::MatrixXd x(5, 2);
  x << 0, 0, 0.1, 0, 0.2, 0, 1, 0, 2, 0;
  return x;
}

TEST(DppTest, GoldenKernelEigenvaluesAndNormalizer) {
  const Eigen::MatrixXd l = RbfKernel(GoldenPoints(), 0.5);
  const double row0[] = {1, 0.9801986733, 0.9231163464, 0.1353352832, 0.0003354626};
  for (int j = 0; j < 5; ++j) EXPECT_NEAR(l(0, j), row0[j], 1e-10);
  const KDpp dpp(l, 2);
  const double eig[] = {0.0003918045, 0.0652521478, 0.8396914693, 1.1089367443, 2.9857278342};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(dpp.eigenvalues()[i], eig[i], 1e-9);
  EXPECT_NEAR(dpp.NormalizerEk(), 7.0731744188, 1e-9);
}

TEST(DppTest, ElementarySymmetricPolynomialsMatchBruteForce) {
  Eigen::VectorXd l3(3);
  l3 << 1, 2, 3;
  const Eigen::MatrixXd e = ElementarySymmetricPolynomials(l3, 3);
  EXPECT_DOUBLE_EQ(e(3, 0), 1);
  EXPECT_DOUBLE_EQ(e(3, 1), 6);
  EXPECT_DOUBLE_EQ(e(3, 2), 11);
  EXPECT_DOUBLE_EQ(e(3, 3), 6);
  // N = 10 random λ: e_k = Σ over k-subsets of the product (DPPy's ESP test).
  Rng rng(3);
  Eigen::VectorXd lam(10);
  for (int i = 0; i < 10; ++i) lam[i] = rng.Uniform(0.1, 3.0);
  const Eigen::MatrixXd table = ElementarySymmetricPolynomials(lam, 10);
  std::vector<double> brute(11, 0.0);
  for (int mask = 0; mask < (1 << 10); ++mask) {
    double prod = 1.0;
    int bits = 0;
    for (int i = 0; i < 10; ++i)
      if (mask & (1 << i)) {
        prod *= lam[i];
        ++bits;
      }
    brute[static_cast<std::size_t>(bits)] += prod;
  }
  for (int k = 0; k <= 10; ++k) EXPECT_NEAR(table(10, k), brute[static_cast<std::size_t>(k)], 1e-9 * brute[static_cast<std::size_t>(k)]);
}

TEST(DppTest, GoldenKDppMarginalsAreExact) {
  const KDpp dpp(RbfKernel(GoldenPoints(), 0.5), 2);
  const Eigen::VectorXd m = dpp.Marginals();
  const double expected[] = {0.3066163638, 0.2883085543, 0.2982762129, 0.5438717977, 0.5629270713};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(m[i], expected[i], 1e-9);
  EXPECT_NEAR(m.sum(), 2.0, 1e-12);
}

// Monte-Carlo: 200k samples of the golden 2-DPP. Singleton and pair frequencies lie within
// 4 binomial standard deviations of the exact values (docs/algorithms.md#k-dpp-sampling).
TEST(DppTest, GoldenKDppSamplesMatchMarginalsAndPairProbabilities) {
  const KDpp dpp(RbfKernel(GoldenPoints(), 0.5), 2);
  const double single[] = {0.3066163638, 0.2883085543, 0.2982762129, 0.5438717977, 0.5629270713};
  const std::map<std::pair<int, int>, double> pair{
      {{0, 1}, 0.0055435592}, {{0, 2}, 0.0209037982}, {{0, 3}, 0.1387897856},
      {{0, 4}, 0.1413792207}, {{1, 2}, 0.0055435592}, {{1, 3}, 0.1358422751},
      {{1, 4}, 0.1413791609}, {{2, 3}, 0.1304499515}, {{2, 4}, 0.1413789040},
      {{3, 4}, 0.1387897856}};
  Rng rng(2024);
  const int n = 200000;
  std::vector<int> count(5, 0);
  std::map<std::pair<int, int>, int> pairs;
  for (int s = 0; s < n; ++s) {
    const std::vector<int> y = dpp.Sample(&rng);
    ASSERT_EQ(y.size(), 2u);
    ASSERT_LT(y[0], y[1]);  // distinct, ascending
    ++count[static_cast<std::size_t>(y[0])];
    ++count[static_cast<std::size_t>(y[1])];
    ++pairs[{y[0], y[1]}];
  }
  double max_err = 0;
  for (int i = 0; i < 5; ++i) {
    const double p = single[i], freq = count[static_cast<std::size_t>(i)] / static_cast<double>(n);
    max_err = std::max(max_err, std::abs(freq - p));
    EXPECT_NEAR(freq, p, 4.0 * std::sqrt(p * (1 - p) / n)) << "item " << i;
  }
  std::printf("golden 2-DPP, %d samples: max |freq - marginal| = %.5f\n", n, max_err);
  for (const auto& [key, p] : pair) {
    const double freq = pairs[key] / static_cast<double>(n);
    EXPECT_NEAR(freq, p, 4.0 * std::sqrt(p * (1 - p) / n) + 1e-12)
        << "pair " << key.first << "," << key.second;
  }
}

// N = 8 random points, k = 3: marginals equal brute force Σ_{S ∋ i} det(L_S) / Σ_S det(L_S).
TEST(DppTest, MarginalsMatchBruteForceSubsetSum) {
  Rng rng(17);
  Eigen::MatrixXd x(8, 2);
  for (int i = 0; i < 8; ++i) x.row(i) << rng.Uniform(), rng.Uniform();
  const Eigen::MatrixXd l = RbfKernel(x, 0.3);
  const KDpp dpp(l, 3);
  Eigen::VectorXd brute = Eigen::VectorXd::Zero(8);
  double total = 0;
  for (int a = 0; a < 8; ++a)
    for (int b = a + 1; b < 8; ++b)
      for (int c = b + 1; c < 8; ++c) {
        const int idx[] = {a, b, c};
        Eigen::Matrix3d s;
        for (int r = 0; r < 3; ++r)
          for (int q = 0; q < 3; ++q) s(r, q) = l(idx[r], idx[q]);
        const double d = s.determinant();
        total += d;
        for (int i : idx) brute[i] += d;
      }
  EXPECT_NEAR(total, dpp.NormalizerEk(), 1e-10 * total);
  const Eigen::VectorXd err = (dpp.Marginals() - brute / total).cwiseAbs();
  for (Eigen::Index i = 0; i < err.size(); ++i) EXPECT_LT(err[i], 1e-10);
}

TEST(DppTest, DisjointSubsetsAreDisjointDeterministicAndSpread) {
  Rng points_rng(8);
  Eigen::MatrixXd x(120, 2);
  for (int i = 0; i < 120; ++i) x.row(i) << points_rng.Uniform(0, 10), points_rng.Uniform(0, 3);
  DppSubsetOptions o;  // k = 20, count = 2, median σ
  Rng a(1), b(1);
  const auto sa = DisjointKDppSubsets(x, o, &a);
  const auto sb = DisjointKDppSubsets(x, o, &b);
  EXPECT_EQ(sa, sb);
  ASSERT_EQ(sa.size(), 2u);
  std::set<int> all;
  for (const auto& s : sa) {
    EXPECT_EQ(s.size(), 20u);
    for (int i : s) all.insert(i);
  }
  EXPECT_EQ(all.size(), 40u);
  // A DPP subset spreads out: its minimum pairwise distance beats that of uniform 20-subsets
  // on average (repulsion), checked against 200 uniform draws.
  auto min_dist = [&](const std::vector<int>& s) {
    double m = 1e300;
    for (std::size_t i = 0; i < s.size(); ++i)
      for (std::size_t j = i + 1; j < s.size(); ++j) m = std::min(m, (x.row(s[i]) - x.row(s[j])).norm());
    return m;
  };
  double dpp_mean = 0, uniform_mean = 0;
  Rng r(5);
  for (int t = 0; t < 200; ++t) {
    dpp_mean += min_dist(DisjointKDppSubsets(x, o, &r)[0]) / 200;
    std::vector<int> perm(120);
    for (int i = 0; i < 120; ++i) perm[static_cast<std::size_t>(i)] = i;
    for (int i = 119; i > 0; --i) std::swap(perm[static_cast<std::size_t>(i)], perm[r.UniformInt(static_cast<std::uint64_t>(i + 1))]);
    perm.resize(20);
    uniform_mean += min_dist(perm) / 200;
  }
  EXPECT_GT(dpp_mean, uniform_mean);
}

TEST(DppTest, BadInputsAreErrors) {
  Eigen::MatrixXd same(3, 2);
  same.setOnes();
  EXPECT_THROW(KDpp(RbfKernel(same, 1.0), 2), Error);  // rank 1 < k
  EXPECT_THROW(KDpp(RbfKernel(GoldenPoints(), 0.5), 0), Error);
  EXPECT_THROW(KDpp(RbfKernel(GoldenPoints(), 0.5), 6), Error);
  EXPECT_THROW(RbfKernel(GoldenPoints(), 0.0), Error);
  DppSubsetOptions o;
  Rng rng(1);
  EXPECT_THROW(DisjointKDppSubsets(GoldenPoints(), o, &rng), Error);  // 40 > 5 points
  o.k = 0;
  EXPECT_THROW(o.Validate(), Error);
}

}  // namespace
}  // namespace gtos::opt
