#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "common/core/error.h"
#include "common/planner/lattice_planner.h"
#include "common/planner/race_setup.h"
#include "common/sim/collision.h"
#include "tests/support/synthetic_track.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

constexpr int K = PlannerConfig::kSpeeds, C = PlannerConfig::kCols;
int Index(int row, int col, int speed) { return (row * C + col) * K + speed; }

// A wide round loop (R = 40 m): locally almost straight.
struct Fixture {
  std::filesystem::path dir = testing::MakeTempDir("planner");
  TrackModel track = [&] {
    testing::SyntheticTrackSpec spec;
    spec.radius = 40.0;
    spec.wobble = 0.0;
    spec.aspect = 1.0;
    spec.raceline_speed = 6.0;
    spec.resolution = 0.05;
    spec.half_width = 1.8;
    return TrackModel::Load(testing::WriteSyntheticTrack(dir, spec));
  }();
  VehicleParams vehicle;
  RaceLine line = PlannerLine(track, vehicle);
  const SpiralLut& lut = SharedSpiralLut(testing::TestLutPath());
  LatticePlanner planner{track, line, lut, vehicle};
  PlannerScratch scratch = [] {
    PlannerScratch sc;
    sc.evaluate_all = true;  // these tests read every candidate's costs
    return sc;
  }();

  VehicleState CarAt(double s, double d, double v) const {
    VehicleState x{};
    line.line.PointAt(s, &x[kX], &x[kY]);
    const double h = line.line.HeadingAt(s);
    x[kX] -= std::sin(h) * d;
    x[kY] += std::cos(h) * d;
    x[kPsi] = h;
    x[kV] = v;
    return x;
  }
};

Fixture& F() {
  static Fixture f;
  return f;
}

AgentParams Agent(double gamma, double w_mc, double w_al, double w_hys, double w_do, double w_co, double w_v1,
                  double w_v2) {
  AgentParams a;
  a.theta = {gamma, w_mc, w_al, w_hys, w_do, w_co, w_v1, w_v2};
  return a;
}

TEST(PlannerTest, ArcLengthTermPrefersTheNearestRow) {
  Fixture& f = F();
  PlannerMemory mem;
  const AgentParams a = Agent(1, 1, 10, 1, 1, 1, 1, 1);
  ASSERT_EQ(f.planner.Plan(a, f.CarAt(10, 0, 4), {}, &mem, &f.scratch), PlanStatus::kOk);
  for (int q = 0; q < K; ++q) {
    EXPECT_LT(f.scratch.cost[Index(0, 5, q)], f.scratch.cost[Index(1, 5, q)]);
    EXPECT_LT(f.scratch.cost[Index(1, 5, q)], f.scratch.cost[Index(2, 5, q)]);
    // The difference is w_al * 0.5 * (S1 - S0) plus the (small) curvature terms.
    const double d_len = f.scratch.length[1 * C + 5] - f.scratch.length[5];
    EXPECT_NEAR(f.scratch.cost[Index(1, 5, q)] - f.scratch.cost[Index(0, 5, q)], 10 * 0.5 * d_len, 0.05);
  }
}

TEST(PlannerTest, RaceLineTermIsQuadraticInTheColumn) {
  Fixture& f = F();
  PlannerMemory mem;
  const AgentParams a = Agent(1, 1, 1, 1, 10, 1, 1, 1);
  f.planner.Plan(a, f.CarAt(10, 0, 4), {}, &mem, &f.scratch);
  for (int c = 0; c < C; ++c) {
    const int k = 1 * C + c;
    if (!f.scratch.feasible(k)) continue;
    const double dc = c - 5;
    // Shape cost minus the other terms = w_do * 0.1 * (c - 5)^2 (first plan: no hysteresis).
    const double rest = 1 * 2.0 * f.scratch.max_kappa[k] + 1 * 0.5 * f.scratch.length[k];
    const double margin = f.scratch.shape_cost[k] - rest >= f.planner.config().margin_cost ? f.planner.config().margin_cost : 0.0;
    EXPECT_NEAR(f.scratch.shape_cost[k] - rest - margin, 10 * 0.1 * dc * dc, 1e-9) << c;
  }
  EXPECT_EQ(mem.chosen_col, 5);
}

TEST(PlannerTest, CurvatureTermPrefersStraightAheadOverReturningToTheLine) {
  Fixture& f = F();
  // The car 0.6 m left of the line, parallel to it: column 7 (+0.6 m) is straight ahead.
  PlannerMemory m1, m2;
  f.planner.Plan(Agent(1, 10, 1, 1, 1, 1, 1, 1), f.CarAt(10, 0.6, 4), {}, &m1, &f.scratch);
  EXPECT_EQ(m1.chosen_col, 7);
  f.planner.Plan(Agent(1, 1, 1, 1, 10, 1, 1, 1), f.CarAt(10, 0.6, 4), {}, &m2, &f.scratch);
  EXPECT_LT(m2.chosen_col, 7);  // pulled toward the line (column 5)
}

TEST(PlannerTest, SpeedRewardPrefersTheFastestScale) {
  Fixture& f = F();
  PlannerMemory mem;
  const AgentParams a = Agent(0.8, 1, 1, 1, 1, 1, 10, 1);
  f.planner.Plan(a, f.CarAt(10, 0, 4), {}, &mem, &f.scratch);
  for (int q = 0; q + 1 < K; ++q) {
    // Same path, faster: cheaper by w_v1 * dv minus w_v2 * dkappa * dv (dkappa ~ 0 on the line).
    const int k = 0 * C + 5;
    const double dv = 0.8 * 0.2 * f.scratch.v_goal[k];
    const double w2 = 1 * (f.scratch.max_kappa[k] - 0.0);
    EXPECT_LT(f.scratch.cost[k * K + q + 1], f.scratch.cost[k * K + q]);
    EXPECT_NEAR(f.scratch.cost[k * K + q] - f.scratch.cost[k * K + q + 1], 10 * dv - w2 * dv, 1.0 * dv);
  }
  EXPECT_NEAR(mem.speed, std::min(0.8 * 1.0 * f.scratch.v_goal[0 * C + 5], 100.0), 1.0);
}

TEST(PlannerTest, OpponentTermAddsTenTimesClosingSpeedToConflictingCandidates) {
  Fixture& f = F();
  const VehicleState ego = f.CarAt(10, 0, 4);
  const VehicleState other = f.CarAt(12.5, 0, 0);  // a standing car 2.5 m ahead on the line
  OpponentObservation opp{true, other[kX], other[kY], other[kPsi]};
  PlannerMemory free_mem, opp_mem;
  const AgentParams a = Agent(1, 1, 1, 1, 1, 7, 1, 1);
  f.planner.Plan(a, ego, {}, &free_mem, &f.scratch);
  const PlannerScratch without = f.scratch;
  PlanStats st;
  f.planner.Plan(a, ego, opp, &opp_mem, &f.scratch, &st);
  EXPECT_GT(st.opponent_conflicts, 0);
  int conflicting = 0;
  for (int i = 0; i < PlannerConfig::kCandidates; ++i) {
    if (!std::isfinite(without.cost[i]) || !std::isfinite(f.scratch.cost[i])) continue;
    const double extra = f.scratch.cost[i] - without.cost[i];
    if (extra > 1e-9) {
      ++conflicting;
      const double v = 1.0 * f.planner.config().speed_scales[i % K] * without.v_goal[i / K];
      EXPECT_NEAR(extra, 7 * 10 * std::max(0.5, v), 1e-9) << i;  // opponent speed estimate 0
    } else {
      EXPECT_NEAR(extra, 0.0, 1e-9);
    }
  }
  EXPECT_GT(conflicting, 0);
  // Straight through the standing car (row 1, on the line) conflicts at every speed.
  for (int q = 0; q < K; ++q) EXPECT_GT(f.scratch.cost[Index(1, 5, q)], without.cost[Index(1, 5, q)]);
}

TEST(PlannerTest, HysteresisIsZeroForThePreviousChoiceAndPositiveForOthers) {
  Fixture& f = F();
  PlannerMemory mem;
  const AgentParams a = Agent(1, 1, 1, 10, 1, 1, 1, 1);
  const VehicleState x = f.CarAt(10, 0.3, 4);
  PlanStats s1, s2;
  f.planner.Plan(a, x, {}, &mem, &f.scratch, &s1);
  const PlannerScratch first = f.scratch;
  f.planner.Plan(a, x, {}, &mem, &f.scratch, &s2);  // same state again: the same path is "previous"
  EXPECT_EQ(s2.chosen, s1.chosen);
  const int k = s1.chosen / K;
  EXPECT_NEAR(f.scratch.shape_cost[k], first.shape_cost[k], 1e-9);
  for (int j = 0; j < PlannerConfig::kSpatial; ++j) {
    if (j != k && f.scratch.feasible(j)) EXPECT_GT(f.scratch.shape_cost[j], first.shape_cost[j]) << j;
  }
}

TEST(PlannerTest, NeverPicksAPathItsCollisionCheckRejects) {
  // A real track, tight corners: every chosen path keeps the footprint off the walls.
  const TrackModel track = TrackModel::Load(testing::TrackDir("Oschersleben"));
  const VehicleParams vp;
  const RaceLine line = PlannerLine(track, vp);
  const LatticePlanner planner(track, line, F().lut, vp);
  World world(track, vp);
  CarStart start;
  line.line.PointAt(0, &start.x, &start.y);
  start.yaw = line.line.HeadingAt(0);
  world.Reset(std::span<const CarStart>(&start, 1), 1);
  PlannerMemory mem;
  PlannerScratch sc;
  const AgentParams a = Agent(1, 1, 1, 1, 1, 1, 10, 1);  // fast and greedy
  int plans = 0;
  for (int k = 0; k < 3000 && !world.state().cars[0].crashed; ++k) {
    PlanStats st;
    const bool due = mem.steps % planner.config().replan_every == 0;
    const CarCommand cmd = planner.Act(a, world.state().cars[0].x, {}, &mem, &sc, &st);
    if (due && st.chosen >= 0) {
      ++plans;
      for (int j = 1; j < PlannerConfig::kSamples; ++j) {
        const double h = std::atan2(mem.py[j] - mem.py[j - 1], mem.px[j] - mem.px[j - 1]);
        ASSERT_FALSE(BoxHitsMap(track.map(), OrientedBox{mem.px[j], mem.py[j], h, vp.length, vp.width}))
            << "plan " << plans << " sample " << j;
      }
    }
    world.Step(std::span<const CarCommand>(&cmd, 1));
  }
  EXPECT_GT(plans, 200);
  EXPECT_FALSE(world.state().cars[0].crashed);
}

// The footprint tests run only where they can change the choice; testing every candidate
// (evaluate_all) must give the same plan bit for bit: the same memory (path, speed, column,
// hints), status, chosen candidate and cost, rejections and unreachable goals. On two real tracks,
// at poses spread over each lap and across its corridor (up to the walls, headings off the
// line, standing to fast, a previous plan for the hysteresis term, an opponent nearby or not),
// for agents that weigh every term heavily in turn.
TEST(PlannerTest, TestingTheFootprintOnlyWhereItDecidesGivesTheSamePlanAsTestingAll) {
  const VehicleParams vp;
  const AgentParams agents[] = {Agent(1, 3, 3, 5, 5, 5, 10, 2), Agent(1, 1, 1, 1, 1, 1, 10, 1),
                                Agent(0.6, 10, 1, 10, 10, 10, 1, 10), Agent(0.8, 1, 10, 1, 1, 10, 1, 10),
                                Agent(0.9, 10, 10, 1, 1, 1, 1, 1)};
  int plans = 0, infeasible = 0, rejections = 0, margins = 0;
  for (const char* name : {"Oschersleben", "Spielberg"}) {
    const TrackModel track = TrackModel::Load(testing::TrackDir(name));
    const RaceLine line = PlannerLine(track, vp);
    const LatticePlanner planner(track, line, F().lut, vp);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    PlannerScratch lazy, all;
    all.evaluate_all = true;
    for (int i = 0; i < 300; ++i) {
      const double s = line.line.length() * u(rng);
      double x0, y0;
      line.line.PointAt(s, &x0, &y0);
      const double h = line.line.HeadingAt(s), d = -1.6 + 3.2 * u(rng);
      VehicleState x{};
      x[kX] = x0 - std::sin(h) * d;
      x[kY] = y0 + std::cos(h) * d;
      x[kPsi] = h + 0.8 * (u(rng) - 0.5);
      x[kV] = 8.0 * u(rng);
      x[kDelta] = 0.6 * (u(rng) - 0.5);
      OpponentObservation opp;
      if (u(rng) < 0.6) {
        double ox, oy;
        const double so = s + 6.0 * u(rng) - 1.0;
        line.line.PointAt(so, &ox, &oy);
        opp = OpponentObservation{true, ox, oy, line.line.HeadingAt(so)};
      }
      const AgentParams& a = agents[i % 5];
      // A previous plan from a little behind (hysteresis, opponent speed estimate).
      PlannerMemory before;
      if (u(rng) < 0.7) {
        VehicleState back = x;
        back[kX] -= 0.5 * std::cos(x[kPsi]);
        back[kY] -= 0.5 * std::sin(x[kPsi]);
        OpponentObservation o0 = opp;
        o0.x -= 0.3;
        planner.Plan(a, back, o0, &before, &lazy);
      }
      PlannerMemory m_lazy = before, m_all = before;
      PlanStats s_lazy, s_all;
      const PlanStatus r_lazy = planner.Plan(a, x, opp, &m_lazy, &lazy, &s_lazy);
      const PlanStatus r_all = planner.Plan(a, x, opp, &m_all, &all, &s_all);
      ASSERT_EQ(r_lazy, r_all) << name << " pose " << i;
      ASSERT_TRUE(m_lazy == m_all) << name << " pose " << i;
      ASSERT_EQ(s_lazy.chosen, s_all.chosen) << name << " pose " << i;
      ASSERT_EQ(s_lazy.chosen_cost, s_all.chosen_cost) << name << " pose " << i;
      ASSERT_EQ(s_lazy.verify_rejections, s_all.verify_rejections) << name << " pose " << i;
      ASSERT_EQ(s_lazy.unreachable, s_all.unreachable) << name << " pose " << i;
      ASSERT_LE(s_lazy.map_collisions, s_all.map_collisions);
      for (int k = 0; k < PlannerConfig::kSpatial; ++k) {
        if (lazy.footprint[k] == PlannerScratch::kUntested) continue;  // tested: the same verdict
        if (lazy.footprint[k] == PlannerScratch::kOffWalls) {  // the margin not tested
          ASSERT_TRUE(all.footprint[k] == PlannerScratch::kNearWall || all.footprint[k] == PlannerScratch::kClear);
          continue;
        }
        ASSERT_EQ(lazy.footprint[k], all.footprint[k]) << name << " pose " << i << " candidate " << k;
        ASSERT_EQ(lazy.shape_cost[k], all.shape_cost[k]);
      }
      ++plans;
      infeasible += r_all != PlanStatus::kOk;
      rejections += s_all.verify_rejections > 0;
      if (s_all.chosen >= 0) margins += all.footprint[s_all.chosen / K] == PlannerScratch::kNearWall;
    }
  }
  // The poses reach the cases that matter: no feasible candidate, closed-loop rejections, a
  // chosen path within the wall margin.
  EXPECT_EQ(plans, 600);
  EXPECT_GT(infeasible, 0);
  EXPECT_GT(rejections, 0);
  EXPECT_GT(margins, 0);
}

TEST(PlannerTest, AgentFilesAreStrict) {
  const auto dir = testing::MakeTempDir("agent");
  auto write = [&](const std::string& text) {
    const auto p = dir / "a.yaml";
    std::ofstream(p) << text;
    return p;
  };
  auto err = [&](const std::string& text) {
    try {
      LoadAgentParams(write(text));
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string ok = "gamma: 0.9\nw_mc: 1\nw_al: 2\nw_hys: 3\nw_do: 4\nw_co: 5\nw_v1: 6\nw_v2: 7\n";
  const AgentParams a = LoadAgentParams(write(ok));
  EXPECT_EQ(a.theta, (std::array<double, 8>{0.9, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_NE(err("gamma: 0.5\nw_mc: 1\nw_al: 2\nw_hys: 3\nw_do: 4\nw_co: 5\nw_v1: 6\nw_v2: 7\n").find("'gamma' = 0.5 is outside [0.6, 1]"), std::string::npos);
  EXPECT_NE(err("gamma: 0.9\nw_mc: 11\nw_al: 2\nw_hys: 3\nw_do: 4\nw_co: 5\nw_v1: 6\nw_v2: 7\n").find("'w_mc' = 11"), std::string::npos);
  EXPECT_NE(err(ok + "w_x: 1\n").find("unknown key 'w_x'"), std::string::npos);
  EXPECT_NE(err("gamma: 0.9\n").find("missing key 'w_mc'"), std::string::npos);
  EXPECT_NE(err("gamma: fast\n").find("'gamma' must be a number"), std::string::npos);
  // The shipped default agent loads.
  EXPECT_NO_THROW(LoadAgentParams(std::filesystem::path(GTOS_DEPLOY_DIR) / "agents" / "default.yaml"));
}

}  // namespace
}  // namespace gtos
