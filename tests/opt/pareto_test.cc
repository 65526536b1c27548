#include "common/opt/pareto.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "common/core/error.h"
#include "common/core/random.h"

namespace gtos::opt {
namespace {

// Brute force: the rank of a point is 0 if nothing dominates it, else 1 + the largest rank
// among its dominators (the definition of the fronts, computed by a fixed-point iteration).
std::vector<int> BruteForceRanks(const Eigen::MatrixXd& f) {
  const int n = static_cast<int>(f.rows());
  std::vector<int> rank(static_cast<std::size_t>(n), 0);
  for (bool changed = true; changed;) {
    changed = false;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        bool dom = true, strict = false;
        for (Eigen::Index m = 0; m < f.cols(); ++m) {
          dom = dom && f(j, m) <= f(i, m);
          strict = strict || f(j, m) < f(i, m);
        }
        if (dom && strict && rank[static_cast<std::size_t>(i)] < rank[static_cast<std::size_t>(j)] + 1) {
          rank[static_cast<std::size_t>(i)] = rank[static_cast<std::size_t>(j)] + 1;
          changed = true;
        }
      }
  }
  return rank;
}

Eigen::MatrixXd RandomIntegerPoints(Rng* rng, int n, int m, int range) {
  Eigen::MatrixXd f(n, m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) f(i, j) = static_cast<double>(rng->UniformInt(static_cast<std::uint64_t>(range)));
  return f;
}

TEST(ParetoTest, DominanceDefinition) {
  const std::vector<double> a{1, 2}, b{1, 3}, c{2, 1};
  EXPECT_TRUE(Dominates(a, b));
  EXPECT_FALSE(Dominates(b, a));
  EXPECT_FALSE(Dominates(a, c));
  EXPECT_FALSE(Dominates(c, a));
  EXPECT_FALSE(Dominates(a, a));  // identical points do not dominate each other
}

// Integer coordinates in a small range give many ties and duplicates
// (docs/algorithms.md#pareto-fronts-and-hypervolume).
TEST(ParetoTest, NonDominatedSortAndFrontMatchBruteForce) {
  Rng rng(5);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + static_cast<int>(rng.UniformInt(60));
    const int m = 2 + static_cast<int>(rng.UniformInt(2));  // 2 or 3 objectives
    const Eigen::MatrixXd f = RandomIntegerPoints(&rng, n, m, 8);
    const std::vector<int> rank = BruteForceRanks(f);
    const auto fronts = NonDominatedSort(f);
    std::vector<int> seen(static_cast<std::size_t>(n), 0);
    for (std::size_t k = 0; k < fronts.size(); ++k)
      for (int i : fronts[k]) {
        ASSERT_EQ(rank[static_cast<std::size_t>(i)], static_cast<int>(k)) << "trial " << trial;
        ++seen[static_cast<std::size_t>(i)];
      }
    for (int s : seen) ASSERT_EQ(s, 1);
    std::vector<int> expected_front;
    for (int i = 0; i < n; ++i)
      if (rank[static_cast<std::size_t>(i)] == 0) expected_front.push_back(i);
    ASSERT_EQ(ParetoFront(f), expected_front) << "trial " << trial;
  }
}

// docs/algorithms.md#pareto-fronts-and-hypervolume: analytic and sampled hypervolumes.
Eigen::MatrixXd SampleFront(const char* name, int n) {
  Eigen::MatrixXd f(n, 2);
  for (int i = 0; i < n; ++i) {
    const double t = n == 1 ? 0.0 : static_cast<double>(i) / (n - 1);
    if (std::string(name) == "zdt1") {
      f(i, 0) = t;
      f(i, 1) = 1.0 - std::sqrt(t);
    } else if (std::string(name) == "zdt2") {
      f(i, 0) = t;
      f(i, 1) = 1.0 - t * t;
    } else {
      const double a = t * std::numbers::pi / 2.0;
      f(i, 0) = std::cos(a);
      f(i, 1) = std::sin(a);
    }
  }
  return f;
}

TEST(ParetoTest, HypervolumeOfSampledFrontsMatchesReferenceValues) {
  struct Case {
    const char* name;
    int n;
    double ref;
    double hv;
  };
  const Case cases[] = {
      {"zdt1", 10, 1.1, 0.8139259454},   {"zdt1", 100, 1.1, 0.8714093689},
      {"zdt1", 1000, 1.1, 0.8761596241}, {"zdt1", 10, 11, 120.6039259454},
      {"zdt1", 100, 11, 120.6614093689}, {"zdt2", 10, 1.1, 0.4898353909},
      {"zdt2", 100, 1.1, 0.5382998334},  {"zdt2", 1000, 1.1, 0.5428329998},
      {"zdt2", 10, 11, 120.2798353909},  {"dtlz2", 10, 1.1, 0.3848388687},
      {"dtlz2", 100, 1.1, 0.4206680496}, {"dtlz2", 1000, 1.1, 0.4242090680},
      {"dtlz2", 10, 11, 120.1748388687},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.name) + " n=" + std::to_string(c.n));
    EXPECT_NEAR(Hypervolume2D(SampleFront(c.name, c.n), {c.ref, c.ref}), c.hv, 1e-9);
  }
  // Dense samples approach the analytic true-front values (1.21 − 1/3, 1.21 − 2/3, 1.21 − π/4).
  EXPECT_NEAR(Hypervolume2D(SampleFront("zdt1", 200000), {1.1, 1.1}), 1.21 - 1.0 / 3.0, 1e-5);
  EXPECT_NEAR(Hypervolume2D(SampleFront("zdt2", 200000), {1.1, 1.1}), 1.21 - 2.0 / 3.0, 1e-5);
  EXPECT_NEAR(Hypervolume2D(SampleFront("dtlz2", 200000), {1.1, 1.1}),
              1.21 - std::numbers::pi / 4.0, 1e-5);
}

// docs/algorithms.md#pareto-fronts-and-hypervolume: nevergrad's 2-D sequence, ref (100, 100): HV
// after each point.
TEST(ParetoTest, HypervolumeFollowsNevergradSequenceAndFiltersPointsBeyondReference) {
  const std::vector<Point2> pts{{110, 110}, {110, 90}, {80, 80}, {50, 50},
                                {50, 50},   {80, 80},  {30, 60}, {60, 30}};
  const double expected[] = {0, 0, 400, 2500, 2500, 2500, 3300, 4100};
  for (std::size_t k = 1; k <= pts.size(); ++k)
    EXPECT_DOUBLE_EQ(Hypervolume2D(std::span(pts.data(), k), {100, 100}), expected[k - 1]);
}

TEST(ParetoTest, ContributionsEqualHypervolumeDifferences) {
  Rng rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::MatrixXd all = RandomIntegerPoints(&rng, 30, 2, 20);
    const std::vector<int> front = ParetoFront(all);
    const Point2 ref = trial % 2 ? Point2{25, 25} : Point2{12, 14};  // some points outside
    const std::vector<double> c = HypervolumeContributions2D(all, front, ref);
    Eigen::MatrixXd s(static_cast<Eigen::Index>(front.size()), 2);
    for (std::size_t k = 0; k < front.size(); ++k) s.row(static_cast<Eigen::Index>(k)) = all.row(front[k]);
    const double hv = Hypervolume2D(s, ref);
    for (std::size_t k = 0; k < front.size(); ++k) {
      Eigen::MatrixXd without(s.rows() - 1, 2);
      for (Eigen::Index r = 0, w = 0; r < s.rows(); ++r)
        if (r != static_cast<Eigen::Index>(k)) without.row(w++) = s.row(r);
      ASSERT_DOUBLE_EQ(c[k], hv - Hypervolume2D(without, ref)) << "trial " << trial;
    }
    // With an infinite reference the two extremes contribute +inf (duplicate-free fronts).
    bool duplicates = false;
    for (std::size_t a = 0; a < front.size(); ++a)
      for (std::size_t b = a + 1; b < front.size(); ++b)
        duplicates = duplicates || all.row(front[a]) == all.row(front[b]);
    if (duplicates) continue;
    const double inf = std::numeric_limits<double>::infinity();
    const std::vector<double> ci = HypervolumeContributions2D(all, front, {inf, inf});
    int infinite = 0;
    for (double x : ci) infinite += std::isinf(x) ? 1 : 0;
    EXPECT_EQ(infinite, front.size() == 1 ? 1 : 2);
  }
}

TEST(ParetoTest, NearOptimalUsesEuclideanDistanceToFrontPoints) {
  Eigen::MatrixXd v(5, 2);
  v << 0, 1,       // front
      1, 0,        // front
      0.2, 1.2,    // distance √0.08 ≈ 0.283 to (0,1): near
      0.5, 0.5,    // distance √0.5 ≈ 0.707: not near
      1.25, 0.0;   // distance 0.25 to (1,0): near
  const std::vector<int> front = ParetoFront(v);
  EXPECT_EQ(front, (std::vector<int>{0, 1, 3}));  // (0.5,0.5) is non-dominated too; (1.3,0) is dominated by (1,0)
  const std::vector<int> two{0, 1};
  EXPECT_EQ(NearOptimal(v, two, 0.3), (std::vector<int>{0, 1, 2, 4}));
  EXPECT_THROW(NearOptimal(v, two, -1.0), Error);
}

}  // namespace
}  // namespace gtos::opt
