#include "common/opt/cmaes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "common/core/error.h"

namespace gtos::opt {
namespace {

double Sphere(const Eigen::VectorXd& x) { return x.squaredNorm(); }

double Rosenbrock(const Eigen::VectorXd& x) {
  double f = 0;
  for (Eigen::Index i = 0; i + 1 < x.size(); ++i)
    f += 100.0 * std::pow(x[i + 1] - x[i] * x[i], 2) + std::pow(1.0 - x[i], 2);
  return f;
}

// Runs generations until the best value of a completed generation is <= target; returns the
// evaluations used (whole generations), or -1 when the budget ran out.
template <class F>
std::int64_t EvaluationsToTarget(Cmaes* es, F f, double target, std::int64_t budget) {
  std::vector<double> values(static_cast<std::size_t>(es->lambda()));
  while (es->evaluations() < budget) {
    for (int i = 0; i < es->lambda(); ++i) values[static_cast<std::size_t>(i)] = f(es->Candidate(i));
    es->TellAll(values);
    if (es->best_f() <= target) return es->evaluations();
  }
  return -1;
}

// Tutorial Table 1 values (docs/algorithms.md#cma-es; they match pycma's doctest for n = 20).
TEST(CmaesParametersTest, DefaultsMatchTutorialTable) {
  struct Row {
    int n, lambda, mu;
    double mueff, cc, cs, c1, cmu, damps, chin, w1;
  };
  const Row rows[] = {
      {2, 6, 3, 2.028611, 0.624555, 0.446205, 0.1548154, 0.08559278, 1.446205, 1.254273, 0.637043},
      {10, 10, 5, 3.167299, 0.29499, 0.284429, 0.01528382, 0.02355178, 1.284429, 3.084727, 0.456273},
      {20, 12, 6, 3.729459, 0.171767, 0.199428, 0.00437235, 0.00921656, 1.199428, 4.416767, 0.402403},
  };
  for (const Row& r : rows) {
    SCOPED_TRACE(r.n);
    const CmaesParameters p = CmaesParameters::Defaults(r.n);
    EXPECT_EQ(p.lambda, r.lambda);
    EXPECT_EQ(p.mu, r.mu);
    // Table values are printed to 6-7 significant digits.
    EXPECT_NEAR(p.mueff, r.mueff, 1e-6 * r.mueff);
    EXPECT_NEAR(p.cc, r.cc, 2e-6 * r.cc);
    EXPECT_NEAR(p.cs, r.cs, 2e-6 * r.cs);
    EXPECT_NEAR(p.c1, r.c1, 2e-6 * r.c1);
    EXPECT_NEAR(p.cmu, r.cmu, 2e-6 * r.cmu);
    EXPECT_NEAR(p.damps, r.damps, 2e-6 * r.damps);
    EXPECT_NEAR(p.chi_n, r.chin, 2e-6 * r.chin);
    EXPECT_NEAR(p.weights[0], r.w1, 2e-6);
    EXPECT_NEAR(p.weights.sum(), 1.0, 1e-15);
    for (int i = 1; i < p.mu; ++i) EXPECT_LT(p.weights[i], p.weights[i - 1]);
  }
  EXPECT_EQ(CmaesParameters::Defaults(8, 100).lambda, 100);
  EXPECT_EQ(CmaesParameters::Defaults(8, 100).mu, 50);
  EXPECT_THROW(CmaesParameters::Defaults(0), Error);
  EXPECT_THROW(CmaesParameters::Defaults(3, 2), Error);
}

// docs/algorithms.md#cma-es: tutorial-conformant CMA-ES reaches 1e-10 on the 10-D sphere from
// x0 = 1, σ0 = 1 in ≈1770 [1650, 1900] evaluations (purecma, 30 seeds): bound < 2500 in ≥ 95 %
// of seeds.
TEST(CmaesTest, Sphere10DReachesTargetWithin2500Evaluations) {
  int successes = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    CmaesOptions o;
    o.x0.assign(10, 1.0);
    o.sigma0 = 1.0;
    o.seed = seed;
    Cmaes es(o);
    const std::int64_t evals = EvaluationsToTarget(&es, Sphere, 1e-10, 2500);
    std::printf("sphere seed %llu: %lld evaluations\n", static_cast<unsigned long long>(seed),
                static_cast<long long>(evals));
    if (evals > 0) ++successes;
  }
  EXPECT_GE(successes, 10);
}

// docs/algorithms.md#cma-es: 10-D Rosenbrock from x0 = 0, σ0 = 0.5, 6310 [5400, 8410] evaluations
// with 29/30 successes for purecma: bound < 9000 in ≥ 80 % of seeds.
TEST(CmaesTest, Rosenbrock10DReachesTargetWithin9000EvaluationsInMostSeeds) {
  int successes = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    CmaesOptions o;
    o.x0.assign(10, 0.0);
    o.sigma0 = 0.5;
    o.seed = seed;
    Cmaes es(o);
    const std::int64_t evals = EvaluationsToTarget(&es, Rosenbrock, 1e-10, 9000);
    std::printf("rosenbrock seed %llu: %lld evaluations\n", static_cast<unsigned long long>(seed),
                static_cast<long long>(evals));
    if (evals > 0) {
      ++successes;
      EXPECT_LT((es.best_x() - Eigen::VectorXd::Ones(10)).norm(), 1e-4);
    }
  }
  EXPECT_GE(successes, 8);
}

bool BitwiseEqual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

// Results told in any order give the same run as results told in index order.
TEST(CmaesTest, TellOrderDoesNotMatter) {
  CmaesOptions o;
  o.x0.assign(6, 0.5);
  o.seed = 99;
  Cmaes forward(o), backward(o);
  for (int g = 0; g < 30; ++g) {
    for (int i = 0; i < forward.lambda(); ++i)
      forward.Tell(g, i, Rosenbrock(forward.Candidate(i)));
    for (int i = backward.lambda() - 1; i >= 0; --i)
      backward.Tell(g, i, Rosenbrock(backward.Candidate(i)));
    ASSERT_TRUE(BitwiseEqual(forward.search_points(), backward.search_points()));
  }
  EXPECT_TRUE(BitwiseEqual(forward.covariance(), backward.covariance()));
  EXPECT_EQ(forward.sigma(), backward.sigma());
}

// A run saved mid-generation (some results told) and restored continues bitwise identically to
// an uninterrupted twin: same candidates every generation, same final state.
TEST(CmaesTest, ResumeAfterRestartIsBitwiseIdentical) {
  CmaesOptions o;
  o.x0 = {2.0, 5.0, 9.0, 0.7, 1.5, 3.0, 4.0, 8.0};
  o.lower = {1, 1, 1, 0.6, 1, 1, 1, 1};
  o.upper = {10, 10, 10, 1.0, 10, 10, 10, 10};
  o.sigma0 = 0.3;
  o.lambda = 12;
  o.seed = 0xABCDEF;
  auto f = [](const Eigen::VectorXd& x) { return Rosenbrock(x / 5.0); };
  Cmaes twin(o), run(o);
  for (int g = 0; g < 40; ++g) {
    for (int i = 0; i < 12; ++i) {
      // Odd indices first, then even: an out-of-order arrival pattern.
      const int idx = i < 6 ? 2 * i + 1 : 2 * (i - 6);
      twin.Tell(g, idx, f(twin.Candidate(idx)));
      run.Tell(g, idx, f(run.Candidate(idx)));
      if (g % 7 == 3 && i == 4) {
        const std::string saved = run.SaveState();
        run = Cmaes::RestoreState(saved);  // the "restart"
        ASSERT_EQ(run.SaveState(), saved);
      }
    }
    ASSERT_TRUE(BitwiseEqual(twin.search_points(), run.search_points())) << "generation " << g;
  }
  EXPECT_EQ(twin.SaveState(), run.SaveState());
  EXPECT_TRUE(BitwiseEqual(twin.covariance(), run.covariance()));
  EXPECT_EQ(twin.best_f(), run.best_f());
}

TEST(CmaesTest, BoxCandidatesStayInsideTheBox) {
  CmaesOptions o;
  o.x0 = {0.8, 5.0};
  o.lower = {0.6, 1.0};
  o.upper = {1.0, 10.0};
  o.sigma0 = 1.0;  // the whole box width
  Cmaes es(o);
  for (int g = 0; g < 150; ++g) {
    for (int i = 0; i < es.lambda(); ++i) {
      const Eigen::VectorXd x = es.Candidate(i);
      EXPECT_GE(x[0], 0.6);
      EXPECT_LE(x[0], 1.0);
      EXPECT_GE(x[1], 1.0);
      EXPECT_LE(x[1], 10.0);
      es.Tell(g, i, std::pow(x[0] - 1.0, 2) + std::pow(x[1] - 3.0, 2));
    }
  }
  // The optimum (1.0, 3.0) has γ on its upper bound; the fold reaches it from both sides.
  EXPECT_NEAR(es.best_x()[0], 1.0, 1e-3);
  EXPECT_NEAR(es.best_x()[1], 3.0, 1e-2);
}

TEST(CmaesTest, BadInputsAreErrors) {
  CmaesOptions o;
  EXPECT_THROW(Cmaes{o}, Error);  // empty x0
  o.x0 = {1.0, 2.0};
  o.sigma0 = 0.0;
  EXPECT_THROW(Cmaes{o}, Error);
  o.sigma0 = 1.0;
  o.lower = {0.0};
  o.upper = {3.0};
  EXPECT_THROW(Cmaes{o}, Error);  // box size
  o.lower = {0.0, 0.0};
  o.upper = {3.0, 1.0};
  EXPECT_THROW(Cmaes{o}, Error);  // x0[1] outside the box
  o.upper = {3.0, 3.0};
  o.sigma0 = 1.5;
  EXPECT_THROW(Cmaes{o}, Error);  // sigma0 wider than the box
  o.sigma0 = 1.0;
  o.lower.clear();
  o.upper.clear();
  Cmaes es(o);
  EXPECT_THROW(es.Tell(1, 0, 1.0), Error);  // wrong generation
  EXPECT_THROW(es.Tell(0, es.lambda(), 1.0), Error);
  EXPECT_THROW(es.Tell(0, 0, std::nan("")), Error);
  es.Tell(0, 0, 1.0);
  EXPECT_THROW(es.Tell(0, 0, 2.0), Error);  // duplicate
  EXPECT_THROW(Cmaes::RestoreState("{}"), Error);
  EXPECT_THROW(Cmaes::RestoreState("not json"), Error);
  try {
    es.Tell(0, -1, 1.0);
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);  // one line
  }
}

}  // namespace
}  // namespace gtos::opt
