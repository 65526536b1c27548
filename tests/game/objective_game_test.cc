// The Objective-Space game on the analytic SyntheticSegmentSimulator: enumeration order,
// prefix sharing vs naive replay, task splitting, game structure, utilities, regrets and
// equilibria against values worked out by hand (no racing simulator).
#include "common/game/objective_game.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/core/error.h"
#include "common/core/random.h"
#include "common/game/best_response.h"
#include "common/game/cfr.h"
#include "common/game/synthetic_simulator.h"

namespace gtos::game {
namespace {

ObjectiveGameConfig Config(int m, int k, double horizon) {
  ObjectiveGameConfig c;
  c.num_segments = m;
  c.num_objectives = k;
  c.step = 1.0;
  c.horizon_s = horizon;
  return c;
}

TEST(ObjectiveGameTest, ConfigCountsAndValidation) {
  const ObjectiveGameConfig c;  // m = 4, k = 2, ε = 1, T = 32
  EXPECT_EQ(c.num_actions(), 4);
  EXPECT_EQ(c.num_joint_actions(), 16);
  EXPECT_EQ(c.num_segment_nodes(), 1 + 16 + 256 + 4096);
  EXPECT_EQ(c.num_games(), 4096);
  EXPECT_EQ(c.LevelOffset(3), 273);
  EXPECT_DOUBLE_EQ(c.segment_seconds(), 8.0);
  auto expect_error = [](ObjectiveGameConfig bad, const char* field) {
    try {
      bad.Validate();
      FAIL() << field;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  ObjectiveGameConfig b = c;
  b.num_segments = 0;
  expect_error(b, "num_segments");
  b = c;
  b.num_objectives = 5;
  expect_error(b, "num_objectives");
  b = c;
  b.step = 0.0;
  expect_error(b, "step");
  b = c;
  b.horizon_s = -1.0;
  expect_error(b, "horizon_s");
}

TEST(ObjectiveGameTest, ActionsMoveOneAxisByEpsilon) {
  ObjectiveGameConfig c;
  c.step = 0.5;
  ObjectivePoint v;
  v.v = {1.0, 2.0, 0.0, 0.0};
  EXPECT_EQ(ApplyAction(v, 0, c).v[0], 1.5);
  EXPECT_EQ(ApplyAction(v, 1, c).v[0], 0.5);
  EXPECT_EQ(ApplyAction(v, 2, c).v[1], 2.5);
  EXPECT_EQ(ApplyAction(v, 3, c).v[1], 1.5);
  EXPECT_EQ(ApplyAction(v, 3, c).v[0], 1.0);
}

// Closed form of the synthetic simulator without momentum and noise: per segment each car
// moves seconds × (base + w_agg·agg + (±)w_int·agg_e·agg_o + w_res·res).
struct Analytic {
  SyntheticSimulatorParams p;
  double RateEgo(const ObjectivePoint& e, const ObjectivePoint& o) const {
    return p.base_speed + p.w_agg * e.v[0] + p.w_interaction * e.v[0] * o.v[0] + p.w_res * e.v[1];
  }
  double RateOpp(const ObjectivePoint& e, const ObjectivePoint& o) const {
    return p.base_speed + p.w_agg * o.v[0] - p.w_interaction * e.v[0] * o.v[0] + p.w_res * o.v[1];
  }
};

TEST(ObjectiveGameTest, EnumerationOrderAndProgressMatchTheClosedForm) {
  const ObjectiveGameConfig c = Config(4, 2, 32.0);
  SyntheticSimulatorParams p;
  p.start_gap = 0.75;
  SyntheticSegmentSimulator sim(p);
  ObjectivePoint e0, o0;
  e0.v = {0.5, 1.0, 0, 0};
  o0.v = {-0.25, 2.0, 0, 0};
  const EnumeratedTree t = EnumerateTree(sim, sim.Start(), e0, o0, c);
  EXPECT_EQ(t.segments_simulated, 4369);
  EXPECT_EQ(sim.calls(), 4369);
  const Analytic an{p};
  // Walk every history (j1, j2, j3) by hand: index = offset(level) + j1·16^(l-1) + ...
  for (int l = 0; l < 4; ++l) {
    const int width = l == 0 ? 1 : (l == 1 ? 16 : (l == 2 ? 256 : 4096));
    const int offset = l == 0 ? 0 : (l == 1 ? 1 : (l == 2 ? 17 : 273));
    for (int code = 0; code < width; ++code) {
      int digits[3] = {0, 0, 0};
      int rest = code;
      for (int i = l - 1; i >= 0; --i) {
        digits[i] = rest % 16;
        rest /= 16;
      }
      ObjectivePoint e = e0, o = o0;
      double se = an.RateEgo(e, o) * 8.0, so = 0.75 + an.RateOpp(e, o) * 8.0;
      for (int i = 0; i < l; ++i) {
        const int ae = digits[i] / 4, ao = digits[i] % 4;
        e.v[ae / 2] += ae % 2 == 0 ? 1.0 : -1.0;
        o.v[ao / 2] += ao % 2 == 0 ? 1.0 : -1.0;
        se += an.RateEgo(e, o) * 8.0;
        so += an.RateOpp(e, o) * 8.0;
      }
      ASSERT_EQ(t.status[offset + code], SegmentStatus::kPlayed);
      ASSERT_NEAR(t.progress_ego[offset + code], se, 1e-9) << l << " " << code;
      ASSERT_NEAR(t.progress_opp[offset + code], so, 1e-9) << l << " " << code;
    }
  }
}

SyntheticSimulatorParams Stateful() {
  SyntheticSimulatorParams p;
  p.momentum = 0.3;
  p.noise = 0.2;
  p.start_gap = 1.5;
  p.collision_threshold = 2.5;  // agg_e + agg_o − res_e − res_o > 2.5 collides
  p.seed = 77;
  return p;
}

TEST(ObjectiveGameTest, PrefixSharedEqualsNaiveReplayBitwise) {
  const ObjectiveGameConfig c = Config(4, 2, 32.0);
  ObjectivePoint e0, o0;
  e0.v = {0.5, 0.0, 0, 0};
  o0.v = {0.0, 0.5, 0, 0};
  SyntheticSegmentSimulator a(Stateful()), b(Stateful());
  const EnumeratedTree shared = EnumerateTree(a, a.Start(), e0, o0, c);
  const EnumeratedTree naive = EnumerateTreeNaive(b, b.Start(), e0, o0, c);
  EXPECT_TRUE(shared.SameRecords(naive));
  // The test means something only if collisions cut some subtrees.
  int collided = 0, not_played = 0, played = 0;
  for (SegmentStatus s : shared.status) {
    collided += s == SegmentStatus::kCollision;
    not_played += s == SegmentStatus::kNotPlayed;
    played += s != SegmentStatus::kNotPlayed;
  }
  EXPECT_GT(collided, 0);
  EXPECT_GT(not_played, 0);
  EXPECT_EQ(shared.segments_simulated, played);
  // Naive: each game replays from the start up to its collision (or all 4 segments).
  std::int64_t replay = 0;
  for (int leaf = 0; leaf < 4096; ++leaf) {
    const std::int64_t path[4] = {0, 1 + leaf / 256, 17 + leaf / 16, 273 + leaf};
    int len = 0;
    while (len < 4 && shared.status[path[len]] != SegmentStatus::kNotPlayed) {
      ++len;
      if (shared.status[path[len - 1]] == SegmentStatus::kCollision) break;
    }
    replay += len;
  }
  EXPECT_EQ(naive.segments_simulated, replay);
  EXPECT_LT(replay, 16384);
  // No collisions: the 4,369 vs 16,384.
  SyntheticSimulatorParams q = Stateful();
  q.collision_threshold = 1e9;
  SyntheticSegmentSimulator x(q), y(q);
  const EnumeratedTree s2 = EnumerateTree(x, x.Start(), e0, o0, c);
  const EnumeratedTree n2 = EnumerateTreeNaive(y, y.Start(), e0, o0, c);
  EXPECT_TRUE(s2.SameRecords(n2));
  EXPECT_EQ(s2.segments_simulated, 4369);
  EXPECT_EQ(n2.segments_simulated, 16384);
}

TEST(ObjectiveGameTest, SubtreeTasksInAnyOrderMergeBitwise) {
  const ObjectiveGameConfig c = Config(4, 2, 32.0);
  ObjectivePoint e0, o0;
  e0.v = {0.5, 0.0, 0, 0};
  o0.v = {0.0, 0.5, 0, 0};
  SyntheticSegmentSimulator whole(Stateful());
  const EnumeratedTree ref = EnumerateTree(whole, whole.Start(), e0, o0, c);
  std::vector<int> order(16);
  for (int i = 0; i < 16; ++i) order[i] = i;
  Rng rng(2024);
  for (int i = 15; i > 0; --i) std::swap(order[i], order[rng.UniformInt(static_cast<std::uint64_t>(i + 1))]);
  std::vector<SubtreeResult> tasks;
  for (int j : order) {
    SyntheticSegmentSimulator worker(Stateful());  // a fresh "worker" per task
    tasks.push_back(EnumerateSubtree(worker, worker.Start(), e0, o0, c, j));
  }
  const EnumeratedTree merged = MergeSubtrees(c, e0, o0, tasks);
  EXPECT_TRUE(merged.SameRecords(ref));
  // Every task replays the root segment once: 15 more than the monolithic enumeration.
  EXPECT_EQ(merged.segments_simulated, ref.segments_simulated + 15);

  std::vector<SubtreeResult> dup = tasks;
  dup[3] = dup[4];
  EXPECT_THROW(MergeSubtrees(c, e0, o0, dup), Error);
  dup.pop_back();
  EXPECT_THROW(MergeSubtrees(c, e0, o0, dup), Error);
  SyntheticSegmentSimulator w(Stateful());
  EXPECT_THROW(EnumerateSubtree(w, w.Start(), e0, o0, c, 16), Error);
}

TEST(ObjectiveGameTest, CollisionsEndGamesAndPruneSubtrees) {
  // m = 3, k = 1, root V's 0: a segment collides when agg_e + agg_o > 1.5. After (+,+) both
  // are at 1: collision at level 1, its 4 children are never played.
  const ObjectiveGameConfig c = Config(3, 1, 24.0);
  SyntheticSimulatorParams p;
  p.collision_threshold = 1.5;
  SyntheticSegmentSimulator a(p), b(p);
  const ObjectivePoint zero;
  const EnumeratedTree t = EnumerateTree(a, a.Start(), zero, zero, c);
  const EnumeratedTree n = EnumerateTreeNaive(b, b.Start(), zero, zero, c);
  EXPECT_TRUE(t.SameRecords(n));
  EXPECT_EQ(t.status[1 + 0], SegmentStatus::kCollision);  // j = (+,+) = 0
  for (int i = 0; i < 4; ++i) EXPECT_EQ(t.status[5 + i], SegmentStatus::kNotPlayed);
  EXPECT_EQ(t.segments_simulated, 1 + 4 + 12);
  // Naive: the 4 games below (+,+) stop after 2 segments, the other 12 play 3.
  EXPECT_EQ(n.segments_simulated, 4 * 2 + 12 * 3);
  // Level-2 collisions: after (+,−) [x=1, y=−1] then (+,+): x=2, y=0 → 2 > 1.5.
  EXPECT_EQ(t.status[5 + 1 * 4 + 0], SegmentStatus::kCollision);
  const ObjectiveGame g = BuildObjectiveGame(t);
  // Decisions: root + 3 uncollided level-1 nodes, two infosets each.
  EXPECT_EQ(g.game.num_infosets(), 8);
}

TEST(ObjectiveGameTest, CollisionInTheFirstSegmentIsATrivialGame) {
  SyntheticSimulatorParams p;
  p.collision_threshold = 0.5;
  SyntheticSegmentSimulator sim(p);
  ObjectivePoint e0;
  e0.v = {1.0, 0.0, 0, 0};
  const ObjectiveGameConfig c = Config(4, 2, 32.0);
  const EnumeratedTree t = EnumerateTree(sim, sim.Start(), e0, ObjectivePoint{}, c);
  EXPECT_EQ(t.segments_simulated, 1);
  std::vector<SubtreeResult> tasks;
  for (int j = 0; j < 16; ++j) {
    SyntheticSegmentSimulator w(p);
    tasks.push_back(EnumerateSubtree(w, w.Start(), e0, ObjectivePoint{}, c, j));
  }
  EXPECT_TRUE(MergeSubtrees(c, e0, ObjectivePoint{}, tasks).SameRecords(t));
  const ObjectiveGame g = BuildObjectiveGame(t);
  EXPECT_EQ(g.game.num_nodes(), 1);
  EXPECT_EQ(g.game.num_infosets(), 0);
  const TreeSolution s = SolveObjectiveGame(g, SolveOptions{});
  EXPECT_TRUE(s.solve.converged);
  EXPECT_EQ(s.solve.nash.nash_conv, 0.0);
  EXPECT_TRUE(s.target.empty());
}

// m = 2, k = 1, T = 16 (8 s segments), V's start at 0, w_agg = 0.5, w_int = 1: the first segment
// is a draw; after actions x', y' ∈ {+1, −1} the ego gains 8·(0.5(x' − y') + 2x'y') metres:
// U = [[16, −8], [−24, 16]] (rows: ego +, −; columns: opponent +, −). Mixed equilibrium: ego
// (5/8, 3/8), opponent (3/8, 5/8), value 1.
class SmallGameTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SyntheticSegmentSimulator sim(p_);
    const ObjectivePoint zero;
    tree_ = EnumerateTree(sim, sim.Start(), zero, zero, Config(2, 1, 16.0));
  }
  SyntheticSimulatorParams p_;
  EnumeratedTree tree_;
};

TEST_F(SmallGameTest, StructureAndUtilities) {
  const ObjectiveGame g = BuildObjectiveGame(tree_);
  const TabularGame& tg = g.game;
  EXPECT_EQ(tree_.segments_simulated, 5);
  ASSERT_EQ(tg.num_infosets(), 2);
  EXPECT_EQ(tg.infoset_name(0), "p0/0/0");
  EXPECT_EQ(tg.infoset_name(1), "p1/0/0");
  EXPECT_EQ(tg.infoset_player(0), 0);
  EXPECT_EQ(tg.infoset_player(1), 1);
  EXPECT_EQ(tg.infoset_nodes(0).size(), 1u);
  EXPECT_EQ(tg.infoset_nodes(1).size(), 2u);  // the opponent does not see the ego's move
  EXPECT_EQ(g.infoset_level[0], 0);
  EXPECT_EQ(g.infoset_segment_node[1], 0);
  const double u[2][2] = {{16, -8}, {-24, 16}};
  for (int ae = 0; ae < 2; ++ae) {
    for (int ao = 0; ao < 2; ++ao) {
      const int leaf = tg.child(tg.child(0, ae), ao);
      EXPECT_EQ(tg.kind(leaf), NodeKind::kTerminal);
      EXPECT_NEAR(tg.utility0(leaf), u[ae][ao], 1e-12);
    }
  }
}

TEST_F(SmallGameTest, RegretsOfTheFirstTwoIterationsByHand) {
  const ObjectiveGame g = BuildObjectiveGame(tree_);
  CfrSolver s(g.game, CfrOptions::Vanilla());
  s.Iterate(1);
  // t=1, ego vs uniform: u(+) = 4, u(−) = −4, v = 0 → R = (4, −4), σ_ego = (1, 0).
  // Opponent (alternating: sees σ_ego = (1, 0)): reach (1, 0); u_opp at (+) = (−16, 8), v = −4
  // → R = (−12, 12), σ_opp = (0, 1).
  auto r = s.cumulative_regret();
  EXPECT_NEAR(r[0], 4, 1e-12);
  EXPECT_NEAR(r[1], -4, 1e-12);
  EXPECT_NEAR(r[2], -12, 1e-12);
  EXPECT_NEAR(r[3], 12, 1e-12);
  EXPECT_NEAR(s.counterfactual_reach_sum()[0], 1, 1e-15);
  EXPECT_NEAR(s.counterfactual_reach_sum()[1], 1, 1e-15);
  s.Iterate(1);
  // t=2, ego vs (0, 1): u = (−8, 16), v = −8 → R = (4, 20), σ_ego = (1/6, 5/6).
  // Opponent: at (+) reach 1/6, u = (−16, 8), v = 8 → (−4, 0); at (−) reach 5/6, u = (24, −16),
  // v = −16 → (100/3, 0). R = (−12 − 4 + 100/3, 12) = (52/3, 12).
  r = s.cumulative_regret();
  EXPECT_NEAR(r[0], 4, 1e-12);
  EXPECT_NEAR(r[1], 20, 1e-12);
  EXPECT_NEAR(r[2], 52.0 / 3, 1e-12);
  EXPECT_NEAR(r[3], 12, 1e-12);
  const auto target = RegretTargets(s);  // root infosets: cf reach 1 per iteration → R/T
  EXPECT_NEAR(target[0], 2, 1e-12);
  EXPECT_NEAR(target[3], 6, 1e-12);
}

TEST_F(SmallGameTest, ConvergesToTheMixedEquilibriumWithZeroRegretTargets) {
  const ObjectiveGame g = BuildObjectiveGame(tree_);
  SolveOptions o;
  o.cfr = CfrOptions::Plus();
  o.target_nash_conv = 1e-4;
  o.max_iterations = 100000;
  const TreeSolution sol = SolveObjectiveGame(g, o);
  EXPECT_TRUE(sol.solve.converged);
  EXPECT_LE(sol.solve.nash.nash_conv, 1e-4);
  EXPECT_NEAR(sol.solve.nash.ev0, 1.0, 1e-3);
  EXPECT_NEAR(sol.average_policy[0], 5.0 / 8, 1e-3);
  EXPECT_NEAR(sol.average_policy[2], 3.0 / 8, 1e-3);
  // Both actions are in the support: their converged regrets → u(a, σ*_{-i}) − v* = 0.
  for (double t : sol.target) EXPECT_NEAR(t, 0.0, 0.05);
}

TEST(ObjectiveGameTest, CollisionGivesZeroAndShiftsTheEquilibrium) {
  // As SmallGameTest, but both at +1 collide: U = [[0, −8], [−24, 16]]. Equilibrium: ego
  // (5/6, 1/6), opponent (1/2, 1/2), value −4.
  SyntheticSimulatorParams p;
  p.collision_threshold = 1.5;
  SyntheticSegmentSimulator sim(p);
  const ObjectivePoint zero;
  const EnumeratedTree t = EnumerateTree(sim, sim.Start(), zero, zero, Config(2, 1, 16.0));
  const ObjectiveGame g = BuildObjectiveGame(t);
  EXPECT_EQ(g.game.utility0(g.game.child(g.game.child(0, 0), 0)), 0.0);
  SolveOptions o;
  o.cfr = CfrOptions::Plus();
  o.target_nash_conv = 2e-4;
  o.max_iterations = 200000;
  const TreeSolution sol = SolveObjectiveGame(g, o);
  EXPECT_TRUE(sol.solve.converged) << sol.solve.nash.nash_conv << " after " << sol.solve.iterations;
  EXPECT_NEAR(sol.solve.nash.ev0, -4.0, 1e-3);
  EXPECT_NEAR(sol.average_policy[0], 5.0 / 6, 1e-3);
  EXPECT_NEAR(sol.average_policy[2], 0.5, 1e-3);
}

TEST(ObjectiveGameTest, DominatedActionGetsItsRegretDeficit) {
  // k = 1, m = 2, w_int = 0: U = 8·0.5·(x' − y') = 4(x' − y'): "+" dominates for both. Pure
  // equilibrium (+, +), value 0; target(−) → u(−, +) − v* = −8 for the ego, and the same for the
  // opponent (its utility is −U).
  SyntheticSimulatorParams p;
  p.w_interaction = 0.0;
  SyntheticSegmentSimulator sim(p);
  const ObjectivePoint zero;
  const EnumeratedTree t = EnumerateTree(sim, sim.Start(), zero, zero, Config(2, 1, 16.0));
  const ObjectiveGame g = BuildObjectiveGame(t);
  SolveOptions o;
  o.cfr = CfrOptions::Vanilla();
  o.target_nash_conv = 1e-3;
  o.max_iterations = 100000;
  const TreeSolution sol = SolveObjectiveGame(g, o);
  EXPECT_TRUE(sol.solve.converged);
  EXPECT_NEAR(sol.target[0], 0.0, 0.05);
  EXPECT_NEAR(sol.target[1], -8.0, 0.05);
  EXPECT_NEAR(sol.target[2], 0.0, 0.05);
  EXPECT_NEAR(sol.target[3], -8.0, 0.05);
}

TEST(ObjectiveGameTest, FullTreeInfosetsAndCfr) {
  const ObjectiveGameConfig c = Config(4, 2, 32.0);
  SyntheticSegmentSimulator sim(SyntheticSimulatorParams{});
  ObjectivePoint e0, o0;
  e0.v = {0.5, 1.0, 0, 0};
  o0.v = {-0.5, 1.5, 0, 0};
  const EnumeratedTree t = EnumerateTree(sim, sim.Start(), e0, o0, c);
  const ObjectiveGame g = BuildObjectiveGame(t);
  const TabularGame& tg = g.game;
  EXPECT_EQ(tg.num_infosets(), 2 * (1 + 16 + 256));
  EXPECT_EQ(tg.num_nodes(), 273 + 4 * 273 + 4096);
  int per_level[3] = {0, 0, 0};
  for (int i = 0; i < tg.num_infosets(); ++i) {
    ++per_level[g.infoset_level[i]];
    EXPECT_EQ(tg.infoset_nodes(i).size(), tg.infoset_player(i) == 0 ? 1u : 4u);
    EXPECT_EQ(tg.infoset_num_actions(i), 4);
    EXPECT_EQ(g.infoset_segment_node[i], c.LevelOffset(g.infoset_level[i]) + g.infoset_code[i]);
  }
  EXPECT_EQ(per_level[0], 2);
  EXPECT_EQ(per_level[1], 32);
  EXPECT_EQ(per_level[2], 512);
  EXPECT_GE(tg.FindInfoset("p1/2/255"), 0);
  // Utility of a leaf = s_ego − s_opp of its segment node.
  const int leaf = tg.child(tg.child(tg.child(tg.child(tg.child(tg.child(0, 3), 1), 2), 0), 1), 2);
  // Path: level-1 joint 3·4+1 = 13, level-2 joint 2·4+0 = 8, level-3 joint 1·4+2 = 6.
  const std::int64_t seg = 273 + (13 * 16 + 8) * 16 + 6;
  EXPECT_EQ(tg.utility0(leaf), t.progress_ego[seg] - t.progress_opp[seg]);
  SolveOptions o;
  o.cfr = CfrOptions::Plus();
  o.target_nash_conv = 1e-3;
  o.max_iterations = 20000;
  o.check_every = 50;
  const TreeSolution sol = SolveObjectiveGame(g, o);
  EXPECT_TRUE(sol.solve.converged);
  EXPECT_LE(sol.solve.nash.exploitability, 5e-4);
}

}  // namespace
}  // namespace gtos::game
