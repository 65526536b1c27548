// CFR against known answers: OpenSpiel's cfr_test thresholds and the golden NashConv sequences
// of docs/algorithms.md#cfr (an independent re-implementation validated against
// OpenSpiel: same update order, so the numbers agree to the printed digits).
#include "common/game/cfr.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "common/core/error.h"
#include "common/game/best_response.h"
#include "common/game/fixtures.h"

namespace gtos::game {
namespace {

struct Golden {
  int iteration;
  double nash_conv;
};

// Runs the solver through the listed iterations and checks NashConv of the average policy.
void ExpectSequence(const TabularGame& g, CfrOptions options, const std::vector<Golden>& want, double tol) {
  CfrSolver s(g, options);
  for (const Golden& w : want) {
    s.Iterate(w.iteration - s.iteration());
    const NashConvResult r = NashConv(g, s.AveragePolicy());
    EXPECT_NEAR(r.nash_conv, w.nash_conv, tol) << "iteration " << w.iteration;
  }
}

TEST(CfrTest, AveragePolicyIsUniformBeforeAnyIteration) {
  const TabularGame g = KuhnPoker();
  CfrSolver s(g, CfrOptions::Vanilla());
  EXPECT_EQ(s.AveragePolicy(), UniformPolicy(g));
}

TEST(CfrTest, KuhnVanillaOpenSpielThresholds) {
  // OpenSpiel CFRTest_KuhnPoker: 300 iterations, values ±1e-3 of ∓1/18, exploitability ≤ 0.05.
  const TabularGame g = KuhnPoker();
  CfrSolver s(g, CfrOptions::Vanilla());
  s.Iterate(300);
  const NashConvResult r = NashConv(g, s.AveragePolicy());
  EXPECT_NEAR(r.ev0, -1.0 / 18, 1e-3);
  EXPECT_LE(r.exploitability, 0.05);
  // Golden (docs/algorithms.md#cfr): NashConv 0.0060679212323, EV0 −0.0557513452664 at 300.
  EXPECT_NEAR(r.nash_conv, 0.0060679212323, 1e-11);
  EXPECT_NEAR(r.ev0, -0.0557513452664, 1e-11);
}

TEST(CfrTest, KuhnVanillaGoldenSequence) {
  const TabularGame g = KuhnPoker();
  ExpectSequence(g, CfrOptions::Vanilla(),
                 {{1, 0.916666666667},
                  {2, 0.541666666667},
                  {3, 0.388888888889},
                  {4, 0.28125},
                  {5, 0.242777777778},
                  {10, 0.137397587634},
                  {50, 0.0303532039086},
                  {100, 0.0164519546318},
                  {200, 0.00665920627264},
                  {1000, 0.00187523329399}},
                 1e-11);
  CfrSolver s(g, CfrOptions::Vanilla());
  const std::map<int, double> ev0 = {{1, 0.125}, {3, -0.0532407407407}, {4, -0.0559895833333},
                                     {5, -0.0481666666667}, {10, -0.0531127103389}, {100, -0.0561472414772},
                                     {1000, -0.0556250315822}};
  for (const auto& [it, v] : ev0) {
    s.Iterate(it - s.iteration());
    EXPECT_NEAR(ExpectedValue(g, s.AveragePolicy()), v, 1e-11) << it;
  }
}

TEST(CfrTest, KuhnSimultaneousUpdatesGoldenSequence) {
  CfrOptions o = CfrOptions::Vanilla();
  o.alternating_updates = false;
  ExpectSequence(KuhnPoker(), o,
                 {{2, 0.625},
                  {3, 0.541666666667},
                  {4, 0.465277777778},
                  {5, 0.377146464646},
                  {10, 0.192417000403},
                  {100, 0.0513494716939},
                  {1000, 0.0145382128171}},
                 1e-11);
}

TEST(CfrTest, KuhnSimultaneousUpdatesTwoStepAverageAt1b) {
  // OpenSpiel python test_simultaneous_two_step_avg_1b_seq_in_kuhn_poker: avg("1b") = [0.25, 0.75].
  const TabularGame g = KuhnPoker();
  CfrOptions o = CfrOptions::Vanilla();
  o.alternating_updates = false;
  CfrSolver s(g, o);
  s.Iterate(2);
  const auto avg = s.AveragePolicy();
  const int i = g.FindInfoset("1b");
  EXPECT_NEAR(avg[g.infoset_offset(i)], 0.25, 1e-15);
  EXPECT_NEAR(avg[g.infoset_offset(i) + 1], 0.75, 1e-15);
}

TEST(CfrTest, KuhnCfrPlusGoldenSequenceAndOpenSpielThresholds) {
  const TabularGame g = KuhnPoker();
  ExpectSequence(g, CfrOptions::Plus(),
                 {{2, 0.527777777778},
                  {3, 0.282634032634},
                  {4, 0.200288600289},
                  {5, 0.146689058992},
                  {10, 0.0653741813367},
                  {50, 0.00559450120928},
                  {100, 0.00238880820222},
                  {200, 0.00058992096703},
                  {1000, 0.000174730645042}},
                 1e-11);
  // CFRPlusTest_KuhnPoker: 200 iterations, value ±1e-3, exploitability ≤ 0.05; EV0 −0.0555626.
  CfrSolver s(g, CfrOptions::Plus());
  s.Iterate(200);
  const NashConvResult r = NashConv(g, s.AveragePolicy());
  EXPECT_NEAR(r.ev0, -1.0 / 18, 1e-3);
  EXPECT_NEAR(r.ev0, -0.0555626, 1e-7);
  EXPECT_LE(r.exploitability, 0.05);
  // CFR+ keeps its regret table non-negative; the unclipped sum is kept apart.
  for (double x : s.cumulative_regret()) EXPECT_GE(x, 0.0);
  bool some_negative = false;
  for (double x : s.instantaneous_regret_sum()) some_negative |= x < 0.0;
  EXPECT_TRUE(some_negative);
}

TEST(CfrTest, LeducGoldenSequences) {
  const TabularGame g = LeducPoker();
  ExpectSequence(g, CfrOptions::Vanilla(), {{10, 1.77715796634}, {100, 0.191432706009}, {300, 0.0710482324819}}, 1e-10);
  ExpectSequence(g, CfrOptions::Plus(), {{10, 1.22087780318}, {100, 0.0268319899418}, {300, 0.00458060966027}}, 1e-10);
  // 1000 iterations: NashConv and EV0 as printed (EV0 to its 6 significant digits).
  for (const CfrOptions o : {CfrOptions::Vanilla(), CfrOptions::Plus()}) {
    CfrSolver s(g, o);
    s.Iterate(1000);
    const NashConvResult r = NashConv(g, s.AveragePolicy());
    const bool plus = o.regret_matching_plus;
    EXPECT_NEAR(r.nash_conv, plus ? 0.000514303232313 : 0.0236356205196, 1e-10) << plus;
    EXPECT_NEAR(r.ev0, plus ? -0.0855935 : -0.0872236, 1e-7) << plus;
  }
}

TEST(CfrTest, BiasedMatchingPenniesConvergesToKnownEquilibrium) {
  const TabularGame g = BiasedMatchingPennies();
  // NashConv to the digits printed by the re-implementation (docs/algorithms.md#cfr).
  ExpectSequence(g, CfrOptions::Vanilla(), {{1, 1.0}, {10, 0.26886}, {100, 0.054488}, {1000, 0.0049849}}, 6e-6);
  ExpectSequence(g, CfrOptions::Plus(), {{10, 0.0643}, {100, 0.01364}, {1000, 0.0015339}}, 6e-5);
  CfrSolver s(g, CfrOptions::Vanilla());
  s.Iterate(1000);
  const auto avg = s.AveragePolicy();
  EXPECT_NEAR(avg[0], 1.0 / 3, 0.01);
  EXPECT_NEAR(avg[2], 1.0 / 3, 0.01);
  EXPECT_NEAR(ExpectedValue(g, avg), 1.0 / 3, 0.01);
  // "Converged regret": at the root of a matrix game R^T(a)/T → u(a, σ*_{-i}) − v* = 0 on the
  // support (both actions here). Bound: the regret-matching guarantee Δ·√|A|/√T (Δ = 4).
  s.Iterate(100000 - s.iteration());
  const double bound = 4.0 * std::sqrt(2.0) / std::sqrt(100000.0);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(s.cumulative_regret()[k] / s.iteration(), 0.0, bound) << k;
}

TEST(CfrTest, WeightedRpsConvergesToKnownEquilibrium) {
  const TabularGame g = WeightedRps();
  ExpectSequence(g, CfrOptions::Vanilla(), {{10, 0.12247}, {100, 0.026641}, {1000, 0.002965}, {10000, 0.000605}},
                 6e-6);
  ExpectSequence(g, CfrOptions::Plus(), {{10, 0.10306}, {100, 0.014456}, {1000, 0.0014115}, {10000, 0.000212}}, 6e-6);
  CfrOptions sim = CfrOptions::Vanilla();
  sim.alternating_updates = false;
  // Simultaneous updates converge much more slowly (0.0451 at 1000, printed to 3 digits). This
  // one depends on the order in which an infoset's histories are summed (regret matching is
  // discontinuous where a regret crosses 0), so it also pins the traversal order.
  ExpectSequence(g, sim, {{1000, 0.0451}}, 5e-5);
  CfrSolver s(g, CfrOptions::Plus());
  s.Iterate(10000);
  const auto avg = s.AveragePolicy();
  const double nash[3] = {0.25, 0.5, 0.25};
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(avg[a], nash[a], 1e-3);
    EXPECT_NEAR(avg[3 + a], nash[a], 1e-3);
  }
  EXPECT_NEAR(ExpectedValue(g, avg), 0.0, 1e-3);
}

TEST(CfrTest, SolveToConvergenceStopsAtTarget) {
  const TabularGame g = KuhnPoker();
  CfrSolver s(g, CfrOptions::Plus());
  SolveOptions o;
  o.cfr = CfrOptions::Plus();
  o.target_nash_conv = 0.01;
  o.check_every = 10;
  o.max_iterations = 1000;
  const SolveResult r = SolveToConvergence(&s, o);
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.nash.nash_conv, 0.01);
  // CFR+ golden: NashConv 0.0654 at 10 (> 0.01), 0.0056 at 50 (≤ 0.01): stops in (10, 50].
  EXPECT_GT(r.iterations, 10);
  EXPECT_LE(r.iterations, 50);
  SolveOptions bad = o;
  bad.max_iterations = 0;
  EXPECT_THROW(bad.Validate(), Error);
}

}  // namespace
}  // namespace gtos::game
