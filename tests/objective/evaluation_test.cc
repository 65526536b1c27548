#include <gtest/gtest.h>

#include <cmath>

#include "common/core/error.h"
#include "common/planner/race_setup.h"
#include "common/objective/evaluation.h"
#include "tests/support/test_paths.h"

namespace gtos::objective {
namespace {

ScenarioOutcome Outcome(double agg, double res, bool crash, bool crash_opp, bool overtake) {
  ScenarioOutcome o;
  o.f_agg = agg;
  o.f_res = res;
  o.crash = crash;
  o.crash_opponent = crash_opp;
  o.overtake = overtake;
  return o;
}

// The paper's exploration bonus on hand-made rollouts: +10 % of |f_agg| per overtake, +10 % of
// |f_agg| and +1 s of f_res per crash into the opponent; a wall crash earns nothing.
TEST(EvaluationTest, ExplorationBonusArithmetic) {
  const BonusWeights w;  // 0.1, 0.1, 1.0
  auto v = BonusedV(Outcome(2.0, 0.5, false, false, false), w);
  EXPECT_EQ(v[0], 2.0);
  EXPECT_EQ(v[1], 0.5);
  v = BonusedV(Outcome(2.0, 0.5, false, false, true), w);
  EXPECT_DOUBLE_EQ(v[0], 2.2);
  EXPECT_EQ(v[1], 0.5);
  v = BonusedV(Outcome(-3.0, 0.25, true, true, false), w);
  EXPECT_DOUBLE_EQ(v[0], -2.7);  // raised: towards zero for a negative f_agg
  EXPECT_DOUBLE_EQ(v[1], 1.25);
  v = BonusedV(Outcome(10.0, 0.2, true, true, true), w);
  EXPECT_DOUBLE_EQ(v[0], 12.0);
  EXPECT_DOUBLE_EQ(v[1], 1.2);
  v = BonusedV(Outcome(4.0, 0.3, true, false, false), w);  // into a wall
  EXPECT_EQ(v[0], 4.0);
  EXPECT_EQ(v[1], 0.3);
  const BonusWeights none{0.0, 0.0, 0.0};
  v = BonusedV(Outcome(10.0, 0.2, true, true, true), none);
  EXPECT_EQ(v[0], 10.0);
  EXPECT_EQ(v[1], 0.2);
}

TEST(EvaluationTest, ScoreIsTheMeanOfBonusedRolloutsWithRates) {
  EvalResult r;
  r.outcomes = {Outcome(2.0, 0.5, false, false, true),   // (2.2, 0.5)
                Outcome(-3.0, 0.25, true, true, false),  // (-2.7, 1.25)
                Outcome(1.0, 0.75, true, false, false),  // (1.0, 0.75)
                Outcome(0.0, 0.5, false, false, false)}; // (0.0, 0.5)
  const GenomeScore s = Score(r, BonusWeights{});
  EXPECT_NEAR(s.v[0], (2.2 - 2.7 + 1.0 + 0.0) / 4, 1e-15);
  EXPECT_NEAR(s.v[1], (0.5 + 1.25 + 0.75 + 0.5) / 4, 1e-15);
  EXPECT_EQ(s.crash_rate, 0.5);
  EXPECT_EQ(s.overtake_rate, 0.25);
  EXPECT_THROW(Score(EvalResult{}, BonusWeights{}), Error);
}

struct Spielberg {
  TrackModel track = TrackModel::Load(testing::TrackDir("Spielberg"));
  RaceLine line = PlannerLine(track, VehicleParams{});
};

Spielberg& S() {
  static Spielberg s;
  return s;
}

TEST(EvaluationTest, ScenariosAreFixedByTheSeedWithinTheirRanges) {
  ScenarioOptions cfg;
  cfg.count = 40;
  cfg.stage_seed = 9;
  const std::vector<Scenario> a = MakeScenarios(cfg, S().line);
  const std::vector<Scenario> b = MakeScenarios(cfg, S().line);
  cfg.count = 5;
  const std::vector<Scenario> prefix = MakeScenarios(cfg, S().line);
  cfg.stage_seed = 10;
  const std::vector<Scenario> other = MakeScenarios(cfg, S().line);
  ASSERT_EQ(a.size(), 40u);
  const double length = S().line.line.length();
  int ahead = 0;
  for (std::size_t j = 0; j < a.size(); ++j) {
    EXPECT_EQ(a[j].opponent.theta, b[j].opponent.theta);
    EXPECT_EQ(a[j].ego_s, b[j].ego_s);
    EXPECT_EQ(a[j].sim_seed, b[j].sim_seed);
    EXPECT_NO_THROW(a[j].opponent.Validate());
    EXPECT_GE(a[j].ego_s, 0.0);
    EXPECT_LT(a[j].ego_s, length);
    EXPECT_GE(std::abs(a[j].opp_offset), cfg.gap_min_m);
    EXPECT_LE(std::abs(a[j].opp_offset), cfg.gap_max_m);
    EXPECT_LE(a[j].ego_v, cfg.start_speed_mps);
    EXPECT_GT(a[j].ego_v, 0.0);
    ahead += a[j].opp_offset > 0 ? 1 : 0;
  }
  EXPECT_GT(ahead, 5);   // both sides occur (P(<= 5 of 40) < 1e-6)
  EXPECT_LT(ahead, 35);
  // Scenario j depends only on (stage seed, j): a smaller set is a prefix.
  for (std::size_t j = 0; j < prefix.size(); ++j) {
    EXPECT_EQ(prefix[j].opponent.theta, a[j].opponent.theta);
    EXPECT_EQ(prefix[j].opp_offset, a[j].opp_offset);
  }
  EXPECT_NE(other[0].ego_s, prefix[0].ego_s);
}

}  // namespace
}  // namespace gtos::objective
