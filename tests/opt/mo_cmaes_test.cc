#include "common/opt/mo_cmaes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "common/core/error.h"

namespace gtos::opt {
namespace {

Point2 Zdt1(const Eigen::VectorXd& x) {
  double s = 0;
  for (Eigen::Index i = 1; i < x.size(); ++i) s += x[i];
  const double g = 1.0 + 9.0 * s / static_cast<double>(x.size() - 1);
  return {x[0], g * (1.0 - std::sqrt(x[0] / g))};
}

Point2 Zdt2(const Eigen::VectorXd& x) {
  double s = 0;
  for (Eigen::Index i = 1; i < x.size(); ++i) s += x[i];
  const double g = 1.0 + 9.0 * s / static_cast<double>(x.size() - 1);
  return {x[0], g * (1.0 - (x[0] / g) * (x[0] / g))};
}

Point2 Dtlz2(const Eigen::VectorXd& x) {
  double g = 0;
  for (Eigen::Index i = 1; i < x.size(); ++i) g += (x[i] - 0.5) * (x[i] - 0.5);
  const double a = x[0] * std::numbers::pi / 2.0;
  return {(1.0 + g) * std::cos(a), (1.0 + g) * std::sin(a)};
}

MoCmaesOptions UnitBox(int n, int mu, std::uint64_t seed, double sigma0 = 0.3) {
  MoCmaesOptions o;
  o.lower.assign(static_cast<std::size_t>(n), 0.0);
  o.upper.assign(static_cast<std::size_t>(n), 1.0);
  o.mu = mu;
  o.sigma0 = sigma0;
  o.seed = seed;
  o.reference_point = {11.0, 11.0};
  return o;
}

template <class F>
void RunGenerations(MoCmaes* es, F f, int generations) {
  for (int g = 0; g < generations; ++g) {
    const int gen = es->generation();
    for (int i = 0; i < es->batch_size(); ++i) es->Tell(gen, i, f(es->Candidate(i)));
  }
}

// Shark's MO-CMA-ES test (docs/algorithms.md#mo-cma-es): μ = 10, 1000 generations, 5 variables,
// ref (11, 11); the population's hypervolume approaches that of the optimal μ = 10 distribution
// (ZDT1 120.613761, ZDT2 120.286820, DTLZ2 120.178966; independently reproduced). Shark
// asserts 5e-3 for one run; we assert 1e-2 in at least 4 of 5 seeds (ZDT2: 3 of 5, its concave
// front can pull a μ = 10 population onto the f_1 = 1 end before it spreads, a known loss of
// diversity), with σ0 = 0.9 box widths as Shark derives it (distance between random points).
// The archive front's hypervolume lies between the population's and the true front's.
TEST(MoCmaesTest, ReachesOptimalMuDistributionHypervolumeOnZdtAndDtlz) {
  struct Case {
    const char* name;
    Point2 (*f)(const Eigen::VectorXd&);
    double optimal_mu10, true_front;
    int min_successes;
  };
  const Case cases[] = {
      {"ZDT1", Zdt1, 120.613761, 121.0 - 1.0 / 3.0, 4},
      {"ZDT2", Zdt2, 120.286820, 121.0 - 2.0 / 3.0, 3},
      {"DTLZ2", Dtlz2, 120.178966, 121.0 - std::numbers::pi / 4.0, 4},
  };
  for (const Case& c : cases) {
    int successes = 0;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      MoCmaes es(UnitBox(5, 10, seed, /*sigma0=*/0.9));
      RunGenerations(&es, c.f, 1001);  // generation 0 evaluates the initial points
      const double hv = es.history().back().population_hypervolume;
      const double archive = es.history().back().archive_hypervolume;
      std::printf("%s seed %llu: population HV %.6f (target %.6f), archive HV %.6f, front %d\n",
                  c.name, static_cast<unsigned long long>(seed), hv, c.optimal_mu10, archive,
                  es.history().back().archive_front_size);
      EXPECT_LE(hv, c.optimal_mu10 + 1e-6) << c.name;  // nothing beats the optimal distribution
      EXPECT_LE(archive, c.true_front + 1e-9) << c.name;
      EXPECT_GE(archive, hv) << c.name;
      if (std::abs(hv - c.optimal_mu10) < 1e-2) ++successes;
    }
    EXPECT_GE(successes, c.min_successes) << c.name;
  }
}

TEST(MoCmaesTest, HypervolumeHistoryIsRecordedAndArchiveNeverShrinks) {
  MoCmaes es(UnitBox(5, 20, 7));
  RunGenerations(&es, Zdt1, 60);
  ASSERT_EQ(es.history().size(), 60u);
  for (std::size_t g = 0; g < es.history().size(); ++g) {
    EXPECT_EQ(es.history()[g].generation, static_cast<int>(g));
    EXPECT_EQ(es.history()[g].evaluations, static_cast<std::int64_t>(20 * (g + 1)));
    if (g > 0) {
      EXPECT_GE(es.history()[g].archive_hypervolume, es.history()[g - 1].archive_hypervolume);
      // (μ+μ) elitism: the survivors' hypervolume never decreases.
      EXPECT_GE(es.history()[g].population_hypervolume,
                es.history()[g - 1].population_hypervolume - 1e-12);
    }
  }
  // The archive front is mutually non-dominated and sorted by f_1.
  const auto& front = es.archive_front();
  for (std::size_t k = 1; k < front.size(); ++k) {
    EXPECT_LT(front[k - 1][0], front[k][0]);
    EXPECT_GT(front[k - 1][1], front[k][1]);
  }
  const Eigen::MatrixXd x = es.PopulationPoints();
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    EXPECT_GE(x.data()[i], 0.0);
    EXPECT_LE(x.data()[i], 1.0);
  }
}

// Saved mid-generation and restored: bitwise the same as an uninterrupted twin, and results
// told in any order give the same run.
TEST(MoCmaesTest, ResumeAfterRestartAndAnyTellOrderAreBitwiseIdentical) {
  MoCmaesOptions o = UnitBox(8, 12, 0x5EED);
  o.lower = {0.6, 1, 1, 1, 1, 1, 1, 1};  // the planner's θ box
  o.upper = {1.0, 10, 10, 10, 10, 10, 10, 10};
  auto f = [](const Eigen::VectorXd& x) {
    Eigen::VectorXd u(x.size());
    u[0] = (x[0] - 0.6) / 0.4;
    for (Eigen::Index i = 1; i < x.size(); ++i) u[i] = (x[i] - 1.0) / 9.0;
    return Zdt1(u);
  };
  MoCmaes twin(o), run(o);
  for (int g = 0; g < 40; ++g) {
    std::vector<Eigen::VectorXd> twin_x;
    for (int i = 0; i < 12; ++i) twin_x.push_back(twin.Candidate(i));
    for (int i = 0; i < 12; ++i) twin.Tell(g, i, f(twin_x[static_cast<std::size_t>(i)]));
    for (int i = 11; i >= 0; --i) {
      ASSERT_EQ(run.Candidate(i), twin_x[static_cast<std::size_t>(i)]) << "generation " << g;
      run.Tell(g, i, f(run.Candidate(i)));
      if (g % 9 == 4 && i == 5) {
        const std::string saved = run.SaveState();
        run = MoCmaes::RestoreState(saved);
        ASSERT_EQ(run.SaveState(), saved);
      }
    }
  }
  EXPECT_EQ(twin.SaveState(), run.SaveState());
  EXPECT_EQ(twin.history().back().population_hypervolume,
            run.history().back().population_hypervolume);
}

TEST(MoCmaesTest, BadInputsAreErrors) {
  MoCmaesOptions o = UnitBox(3, 4, 1);
  o.mu = 1;
  EXPECT_THROW(MoCmaes{o}, Error);
  o.mu = 4;
  o.sigma0 = 2.0;
  EXPECT_THROW(MoCmaes{o}, Error);
  o.sigma0 = 0.2;
  o.initial_points = {{0.5, 0.5, 0.5}};
  EXPECT_THROW(MoCmaes{o}, Error);  // 1 point for mu = 4
  o.initial_points.assign(4, {0.5, 0.5, 1.5});
  EXPECT_THROW(MoCmaes{o}, Error);  // outside the box
  o.initial_points.clear();
  o.reference_point = {std::numeric_limits<double>::infinity(), 1.0};
  EXPECT_THROW(MoCmaes{o}, Error);
  o.reference_point = {1.0, 1.0};
  MoCmaes es(o);
  EXPECT_THROW(es.Tell(1, 0, {0.0, 0.0}), Error);
  EXPECT_THROW(es.Tell(0, 4, {0.0, 0.0}), Error);
  EXPECT_THROW(es.Tell(0, 0, {std::nan(""), 0.0}), Error);
  es.Tell(0, 0, {0.0, 0.0});
  EXPECT_THROW(es.Tell(0, 0, {0.0, 0.0}), Error);
  EXPECT_THROW(MoCmaes::RestoreState("{\"format\":\"x\"}"), Error);
}

}  // namespace
}  // namespace gtos::opt
