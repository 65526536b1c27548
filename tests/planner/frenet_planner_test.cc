#include "common/planner/frenet_planner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <type_traits>

#include "common/core/angles.h"
#include "common/control/solo_laps.h"
#include "common/planner/race_setup.h"
#include "common/planner/rollout.h"
#include "common/raceline/velocity_profile.h"
#include "tests/support/synthetic_track.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

static_assert(std::is_trivially_copyable_v<FrenetMemory>, "FrenetMemory must be a plain value");
static_assert(std::is_trivially_copyable_v<RaceSnapshot>, "RaceSnapshot must be a plain value");

const SpiralLut& Lut() { return SharedSpiralLut(testing::TestLutPath()); }

AgentParams DefaultAgent() {
  return LoadAgentParams(std::filesystem::path(GTOS_DEPLOY_DIR) / "agents" / "default.yaml");
}

// ---- Polynomials ----------------------------------------------------------------------------

// Simpson's rule for the squared jerk (exact for the quartic's squared jerk, a quadratic, and to
// rounding with 2000 intervals for the quintic's, a quartic).
template <class P>
double NumericJerk(const P& p, double T) {
  const int n = 2000;
  const double h = T / n;
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double j = p.Jerk(i * h);
    sum += (i == 0 || i == n ? 1.0 : (i % 2 ? 4.0 : 2.0)) * j * j;
  }
  return sum * h / 3.0;
}

TEST(FrenetPolynomialTest, QuinticMeetsItsSixBoundaryConditions) {
  struct Case {
    double x0, v0, a0, x1, v1, a1, T;
  };
  for (const Case& c : {Case{0.3, -0.4, 1.2, -1.1, 0.0, 0.0, 1.7}, Case{-2.0, 3.0, -5.0, 4.5, 1.5, 2.0, 0.6},
                        Case{0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 2.0}, Case{10.0, 8.0, 0.0, 30.0, 6.0, -1.0, 3.0}}) {
    const QuinticPolynomial p = QuinticFromBoundary(c.x0, c.v0, c.a0, c.x1, c.v1, c.a1, c.T);
    const double tol = 1e-12 * (1.0 + std::fabs(c.x1) + std::fabs(c.x0));
    EXPECT_EQ(p.X(0.0), c.x0);
    EXPECT_EQ(p.V(0.0), c.v0);
    EXPECT_EQ(p.A(0.0), c.a0);
    EXPECT_NEAR(p.X(c.T), c.x1, 10 * tol);
    EXPECT_NEAR(p.V(c.T), c.v1, 10 * tol);
    EXPECT_NEAR(p.A(c.T), c.a1, 10 * tol);
    EXPECT_NEAR(SquaredJerkIntegral(p, c.T), NumericJerk(p, c.T), 1e-9 * (1.0 + NumericJerk(p, c.T)));
  }
  // Rest to rest over D in T: the minimum-jerk profile D (10 tau^3 - 15 tau^4 + 6 tau^5) and its
  // squared-jerk integral 720 D^2 / T^5.
  const double D = 0.75, T = 1.5;
  const QuinticPolynomial m = QuinticFromBoundary(0, 0, 0, D, 0, 0, T);
  EXPECT_NEAR(m.c[3], 10 * D / std::pow(T, 3), 1e-14);
  EXPECT_NEAR(m.c[4], -15 * D / std::pow(T, 4), 1e-14);
  EXPECT_NEAR(m.c[5], 6 * D / std::pow(T, 5), 1e-14);
  EXPECT_NEAR(SquaredJerkIntegral(m, T), 720 * D * D / std::pow(T, 5), 1e-12);
}

TEST(FrenetPolynomialTest, QuarticMeetsItsFiveBoundaryConditions) {
  struct Case {
    double x0, v0, a0, v1, a1, T;
  };
  for (const Case& c : {Case{5.0, 2.0, 0.5, 7.0, 0.0, 1.2}, Case{0.0, 8.0, -3.0, 0.0, 0.0, 2.0},
                        Case{-1.0, 0.0, 0.0, 4.0, 1.0, 0.8}}) {
    const QuarticPolynomial p = QuarticFromBoundary(c.x0, c.v0, c.a0, c.v1, c.a1, c.T);
    EXPECT_EQ(p.X(0.0), c.x0);
    EXPECT_EQ(p.V(0.0), c.v0);
    EXPECT_EQ(p.A(0.0), c.a0);
    EXPECT_NEAR(p.V(c.T), c.v1, 1e-12 * (1 + std::fabs(c.v1)));
    EXPECT_NEAR(p.A(c.T), c.a1, 1e-12 * (1 + std::fabs(c.a1)));
    EXPECT_NEAR(SquaredJerkIntegral(p, c.T), NumericJerk(p, c.T), 1e-9 * (1.0 + NumericJerk(p, c.T)));
  }
  // From v0 to v1 with zero accelerations: v(t) = v0 + (v1 - v0)(3 tau^2 - 2 tau^3), distance
  // (v0 + v1) T / 2, squared-jerk integral 12 (v1 - v0)^2 / T^3.
  const double v0 = 2.0, v1 = 6.5, T = 1.6;
  const QuarticPolynomial q = QuarticFromBoundary(0, v0, 0, v1, 0, T);
  for (double tau : {0.25, 0.5, 0.8}) {
    EXPECT_NEAR(q.V(tau * T), v0 + (v1 - v0) * (3 * tau * tau - 2 * tau * tau * tau), 1e-12);
  }
  EXPECT_NEAR(q.X(T), 0.5 * (v0 + v1) * T, 1e-12);
  EXPECT_NEAR(SquaredJerkIntegral(q, T), 12 * (v1 - v0) * (v1 - v0) / (T * T * T), 1e-11);
}

// ---- Frenet frame on a circle ---------------------------------------------------------------

ClosedPolyline Circle(double r, int n) {
  std::vector<double> x(n), y(n);
  for (int i = 0; i < n; ++i) {
    x[i] = r * std::cos(2 * M_PI * i / n);
    y[i] = r * std::sin(2 * M_PI * i / n);
  }
  return ClosedPolyline(x, y);
}

TEST(FrenetFrameTest, CartesianAndBackOnACircle) {
  const double R = 10.0;
  const int n = 3600;
  const FrenetFrame f(Circle(R, n));
  const double L = f.length();
  // The polyline's perimeter: 2 n R sin(pi / n).
  EXPECT_NEAR(L, 2 * n * R * std::sin(M_PI / n), 1e-9);
  for (double s : {0.0, 3.3, 17.0, 40.0, L - 0.01}) {
    const FrenetFrame::Point p = f.At(s);
    const double phi = 2 * M_PI * s / L;  // s is proportional to the angle
    EXPECT_NEAR(p.kappa, 1.0 / R, 1e-4) << s;
    EXPECT_NEAR(p.dkappa, 0.0, 1e-6) << s;
    EXPECT_NEAR(WrapToPi(p.theta - (phi + M_PI / 2)), 0.0, 1e-6) << s;
    for (double d : {-1.5, -0.4, 0.0, 0.7, 2.0}) {
      double x, y;
      f.ToCartesian(s, d, &x, &y);
      // d > 0 is to the left of a counter-clockwise circle: inward, at radius R - d.
      EXPECT_NEAR(x, (R - d) * std::cos(phi), 2e-5) << s << " " << d;
      EXPECT_NEAR(y, (R - d) * std::sin(phi), 2e-5) << s << " " << d;
      const FrenetPoint back = f.Project(x, y);
      EXPECT_NEAR(f.Delta(s, back.s), 0.0, 1e-9) << s << " " << d;
      EXPECT_NEAR(back.d, d, 1e-9) << s << " " << d;
    }
  }
  // A point moving at constant offset d and constant s' on the circle: speed s' (R - d) / R,
  // heading the tangent, path curvature 1 / (R - d), no acceleration.
  for (double d : {-1.0, 0.0, 1.5}) {
    FrenetState fs;
    fs.s = 12.0;
    fs.s_d = 5.0;
    fs.d = d;
    const CartesianState c = f.ToCartesian(fs);
    EXPECT_NEAR(c.v, 5.0 * (R - d) / R, 1e-4) << d;
    EXPECT_NEAR(c.kappa, 1.0 / (R - d), 1e-5) << d;
    EXPECT_NEAR(c.a, 0.0, 1e-6) << d;
    EXPECT_NEAR(WrapToPi(c.theta - f.At(12.0).theta), 0.0, 1e-12) << d;
  }
  // A full state with every derivative round-trips through the Cartesian state.
  FrenetState g;
  g.s = 25.0;
  g.s_d = 4.0;
  g.s_dd = -1.5;
  g.d = 0.6;
  g.d_d = 0.8;
  g.d_dd = -0.3;
  const FrenetState h = f.ToFrenet(f.ToCartesian(g));
  EXPECT_NEAR(h.s, g.s, 1e-9);
  EXPECT_NEAR(h.d, g.d, 1e-9);
  EXPECT_NEAR(h.s_d, g.s_d, 1e-9);
  EXPECT_NEAR(h.d_d, g.d_d, 1e-9);
  EXPECT_NEAR(h.s_dd, g.s_dd, 1e-6);
  EXPECT_NEAR(h.d_dd, g.d_dd, 1e-6);
  // And the Cartesian curvature of a lateral move matches the curvature of the sampled points
  // (three-point circles), which knows nothing of the formulas.
  const FrenetCandidate c{QuarticFromBoundary(0, 4.0, 0, 4.0, 0, 2.0), QuinticFromBoundary(0, 0, 0, 1.0, 0, 0, 2.0), 2.0};
  for (double t : {0.4, 1.0, 1.5}) {
    const double dt = 0.05;  // 0.2 m: many polyline vertices between the points
    double px[3], py[3];
    for (int k = 0; k < 3; ++k) {
      const FrenetState q = EvaluateCandidate(c, t + (k - 1) * dt);
      f.ToCartesian(q.s, q.d, &px[k], &py[k]);
    }
    const double ax = px[0] - px[1], ay = py[0] - py[1], bx = px[2] - px[1], by = py[2] - py[1];
    const double cross = ax * by - ay * bx;
    const double menger = -2.0 * cross / (std::hypot(ax, ay) * std::hypot(bx, by) * std::hypot(bx - ax, by - ay));
    EXPECT_NEAR(f.ToCartesian(EvaluateCandidate(c, t)).kappa, menger, 2e-3) << t;
  }
}

// ---- Planner on synthetic tracks --------------------------------------------------------------

struct Oval {
  std::filesystem::path dir = testing::MakeTempDir("frenet");
  TrackModel track = [&] {
    testing::SyntheticTrackSpec spec;
    spec.name = "WideLoop";
    spec.radius = 30.0;
    spec.wobble = 0.0;
    spec.aspect = 1.0;
    spec.raceline_speed = 7.0;
    spec.half_width = 1.4;
    spec.resolution = 0.08;
    return TrackModel::Load(testing::WriteSyntheticTrack(dir, spec));
  }();
  VehicleParams vp;
  RaceLine line = FrenetLine(track, vp);
  RaceLine planner_line = PlannerLine(track, vp);
};
Oval& O() {
  static Oval o;
  return o;
}

VehicleState OnLineState(const RaceLine& line, double s, double d, double v) {
  const CarStart c = Race::OnLine(line, s, d, v);
  VehicleState x{};
  x[kX] = c.x;
  x[kY] = c.y;
  x[kPsi] = c.yaw;
  x[kV] = c.v;
  return x;
}

TEST(FrenetPlannerTest, ACandidateThroughAWallIsRejected) {
  Oval& o = O();
  FrenetConfig config;
  config.opponent_margin_growth = 0.1;  // m/s (the margins around the other car below)
  const FrenetPlanner planner(o.track, o.line, o.vp, config);
  std::array<CartesianState, FrenetConfig::kSteps + 1> samples{};
  // From the line at 3 m/s: staying on it passes; ending 2.5 m to the left or to the right (the
  // walls are drawn 1.4 m from the centre line) hits a wall.
  const QuarticPolynomial lon = QuarticFromBoundary(10.0, 3.0, 0.0, 3.0, 0.0, 1.6);
  double t_fail = 0.0;
  EXPECT_EQ(planner.Check({lon, QuinticFromBoundary(0, 0, 0, 0.0, 0, 0, 1.6), 1.6}, {}, samples, &t_fail),
            FrenetCheck::kOk);
  EXPECT_TRUE(std::isinf(t_fail));
  for (double d1 : {2.5, -2.5}) {
    EXPECT_EQ(planner.Check({lon, QuinticFromBoundary(0, 0, 0, d1, 0, 0, 1.6), 1.6}, {}, samples, &t_fail),
              FrenetCheck::kWall)
        << d1;
    // It fails where the footprint grown by the 0.06 m margin first covers a wall cell centre:
    // w0 from the line (the distance field there, +-0.05 m of rasterization along the loop), less
    // 0.215 m (the grown half width, box aligned) to 0.41 m (its half diagonal).
    const double w0 = o.track.WallDistance(samples[0].x, samples[0].y);
    const FrenetState at = EvaluateCandidate({lon, QuinticFromBoundary(0, 0, 0, d1, 0, 0, 1.6), 1.6}, t_fail);
    EXPECT_GT(std::fabs(at.d), w0 - 0.05 - 0.42) << d1;
    EXPECT_LT(std::fabs(at.d), w0 + 0.05 - 0.2) << d1;
    EXPECT_LT(t_fail, 1.6) << d1;
  }
  // A car standing on the line 6 m ahead: staying on the line at 3 m/s meets it.
  FrenetPrediction p;
  p.present = true;
  p.s = 16.0;
  std::array<OrientedBox, FrenetConfig::kSteps + 1> boxes{};
  planner.PredictOpponent(p, boxes);
  EXPECT_EQ(planner.Check({lon, QuinticFromBoundary(0, 0, 0, 0.0, 0, 0, 1.6), 1.6}, boxes, samples, &t_fail),
            FrenetCheck::kCar);
  // Contact when the centres are 0.58 m (the two half lengths) plus the margin m0 + g t apart.
  const double m0 = planner.config().opponent_margin_long, g = planner.config().opponent_margin_growth;
  const double t_contact = (6.0 - 0.58 - m0) / (3.0 + g);
  EXPECT_GE(t_fail, t_contact);
  EXPECT_LE(t_fail, t_contact + planner.horizon() / FrenetConfig::kSteps);
  // Passing it 0.8 m to the left clears it (and the wall): 0.31 m (the half widths) plus its
  // lateral margin 0.12 + 0.1 t stay below 0.8 m over the 2-s horizon.
  EXPECT_EQ(planner.Check({lon, QuinticFromBoundary(0, 0, 0, 0.8, 0, 0, 1.2), 1.2}, boxes, samples, &t_fail),
            FrenetCheck::kOk) << t_fail;

}

TEST(FrenetPlannerTest, SamePlanForTheSameInputsBitwise) {
  Oval& o = O();
  const FrenetPlanner planner(o.track, o.line, o.vp);
  const VehicleState ego = OnLineState(o.line, 5.0, 0.2, 5.0);
  const VehicleState other = OnLineState(o.line, 11.0, 0.0, 3.0);
  const OpponentObservation opp{true, other[kX], other[kY], other[kPsi]};
  FrenetScratch s1, s2;
  FrenetMemory m1, m2;
  FrenetStats st1, st2;
  planner.Plan(ego, opp, &m1, &s1, &st1);
  planner.Plan(ego, opp, &m2, &s2, &st2);
  EXPECT_TRUE(m1 == m2);
  EXPECT_EQ(st1.chosen, st2.chosen);
  // A used scratch gives the same plan as a fresh one.
  FrenetMemory m3;
  planner.Plan(ego, opp, &m3, &s1);
  EXPECT_TRUE(m3 == m1);
  EXPECT_TRUE(m1.has_plan);
  EXPECT_GE(st1.chosen, 0);
}

// When no candidate passes, the fallback keeps the one that failed latest; a check stops at the
// first failing sample, so that candidate's samples beyond it are whatever the scratch held. The
// stored plan must not depend on that history: a scratch full of another plan's samples (here:
// 1e3 m away) gives the plan of a fresh one, bit for bit. (Before the fix, the stale tail went
// into the plan: the unseen opponent drove differently in two races from the same start.)
TEST(FrenetPlannerTest, AFallbackPlanDoesNotDependOnTheScratchsHistory) {
  Oval& o = O();
  const FrenetPlanner planner(o.track, o.line, o.vp);
  int fallbacks = 0;
  for (double yaw : {0.9, -0.9, 1.2}) {
    for (double v : {4.0, 7.0}) {
      // Off the line and turned towards a wall at speed: every candidate fails somewhere.
      VehicleState ego = OnLineState(o.line, 5.0, yaw > 0 ? 0.9 : -0.9, v);
      ego[kPsi] += yaw;
      const OpponentObservation none{};
      FrenetScratch fresh, used;
      for (CartesianState& c : used.samples) c = CartesianState{1e3, 1e3, 0.0, 50.0, 0.0, 0.0};
      used.best_samples = used.samples;
      FrenetMemory m1, m2;
      FrenetStats st;
      planner.Plan(ego, none, &m1, &fresh, &st);
      planner.Plan(ego, none, &m2, &used);
      fallbacks += st.fallback;
      EXPECT_TRUE(m1 == m2) << "yaw " << yaw << " v " << v << " fallback " << st.fallback;
    }
  }
  EXPECT_GT(fallbacks, 0) << "no case reached the fallback: the test tests nothing";
}

// A slower car ahead on a wide loop: the Frenet car passes it without touching it; with its
// lateral offsets all 0 (it may not leave the line) it follows it without touching it.
TEST(FrenetPlannerTest, ASlowerCarAheadIsPassedOrFollowedWithoutCollision) {
  Oval& o = O();
  Race race(o.track, o.planner_line, Lut(), o.vp);
  const CarStart starts[2] = {Race::OnLine(o.line, 0.0, 0.0, 3.0), Race::OnLine(o.line, 6.0, 0.0, 3.0)};
  const RaceSnapshot s0 = race.Start(starts, 3);
  PurePursuitConfig pc;
  pc.model = true;
  pc.vehicle = o.vp;
  pc.delay = o.vp.steer_delay_steps * 0.01;
  pc.speed_scale = 0.5;
  const PurePursuit slow(o.line, pc);  // blind to the Frenet car
  const AgentParams agents[2] = {DefaultAgent(), DefaultAgent()};
  RolloutConfig cfg;
  cfg.duration = 25.0;
  cfg.pursuit[1] = &slow;
  const FrenetPlanner passer(o.track, o.line, o.vp);
  cfg.frenet[0] = &passer;
  const RolloutResult pass = race.Run(s0, agents, cfg);
  EXPECT_FALSE(pass.cars[0].collision || pass.cars[1].collision) << pass.cars[0].collision_time;
  EXPECT_GE(pass.cars[0].overtakes, 1);
  EXPECT_GT(pass.gap_m, 5.0);  // it is well ahead at the end
  std::printf("pass: gap %.2f m at %.1f s, overtake at %.2f s\n", pass.gap_m, pass.time,
              pass.overtakes.empty() ? -1.0 : pass.overtakes.front().time);
  FrenetConfig keep;
  keep.offsets.fill(0.0);
  const FrenetPlanner follower(o.track, o.line, o.vp, keep);
  cfg.frenet[0] = &follower;
  const RolloutResult follow = race.Run(s0, agents, cfg);
  EXPECT_FALSE(follow.cars[0].collision || follow.cars[1].collision) << follow.cars[0].collision_time;
  EXPECT_EQ(follow.cars[0].overtakes, 0);
  EXPECT_LT(follow.gap_m, -0.6);  // behind, not touching
  EXPECT_GT(follow.gap_m, -8.0);  // and close: it follows, it does not stop
  std::printf("follow: gap %.2f m at %.1f s\n", follow.gap_m, follow.time);
}

// Side by side, the other car (pure pursuit, blind) steers back to its line, through the Frenet
// car's lane: two blind pursuit cars started so collide; the Frenet car in place of one sees the
// other coming and gives way.
TEST(FrenetPlannerTest, ACarCuttingAcrossFromAlongsideIsAvoided) {
  Oval& o = O();
  Race race(o.track, o.planner_line, Lut(), o.vp);
  const CarStart starts[2] = {Race::OnLine(o.line, 10.0, 0.35, 3.0), Race::OnLine(o.line, 10.0, -0.35, 3.0)};
  const RaceSnapshot s0 = race.Start(starts, 4);
  PurePursuitConfig pc;
  pc.model = true;
  pc.vehicle = o.vp;
  pc.delay = o.vp.steer_delay_steps * 0.01;
  const PurePursuit blind(o.line, pc);
  const AgentParams agents[2] = {DefaultAgent(), DefaultAgent()};
  RolloutConfig cfg;
  cfg.duration = 10.0;
  cfg.pursuit = {&blind, &blind};
  const RolloutResult both_blind = race.Run(s0, agents, cfg);
  EXPECT_TRUE(both_blind.cars[0].collision && both_blind.cars[0].collision_kind == CollisionKind::kCar);
  const FrenetPlanner planner(o.track, o.line, o.vp);
  cfg.pursuit = {nullptr, &blind};
  cfg.frenet[0] = &planner;
  const RolloutResult r = race.Run(s0, agents, cfg);
  EXPECT_FALSE(r.cars[0].collision || r.cars[1].collision) << r.cars[0].collision_time;
  EXPECT_GT(r.cars[0].progress, 40.0);  // it drives on
  std::printf("cut across: blind pair collide at %.2f s; Frenet gap %.2f m after %.1f s\n",
              both_blind.cars[0].collision_time, r.gap_m, r.time);
}

// The Frenet car's memory is in the snapshot: a segment's end seeds the next exactly, and the
// same start gives the same race.
TEST(FrenetPlannerTest, SnapshotCopyAndRestoreGiveTheSameContinuation) {
  Oval& o = O();
  Race race(o.track, o.planner_line, Lut(), o.vp);
  const CarStart starts[2] = {Race::OnLine(o.planner_line, 0.0, 0.3, 3.0), Race::OnLine(o.planner_line, 4.0, -0.3, 3.0)};
  const RaceSnapshot s0 = race.Start(starts, 9);
  const FrenetPlanner planner(o.track, o.line, o.vp);
  const AgentParams agents[2] = {DefaultAgent(), DefaultAgent()};
  RolloutConfig cfg;
  cfg.duration = 6.0;
  cfg.frenet[1] = &planner;
  const RolloutResult full = race.Run(s0, agents, cfg);
  RolloutConfig half = cfg;
  half.duration = 3.0;
  const RolloutResult h1 = race.Run(s0, agents, half);
  const RaceSnapshot copy = h1.end;  // a plain value
  const RolloutResult h2 = race.Run(copy, agents, half);
  const RolloutResult h2b = race.Run(copy, agents, half);
  EXPECT_TRUE(h1.end.frenet[1].has_plan);
  EXPECT_TRUE(h2.end == h2b.end);
  EXPECT_TRUE(h2.end == full.end);
  EXPECT_TRUE(h2.end.frenet[1] == full.end.frenet[1]);
  EXPECT_GT(full.cars[1].plans, 100);  // 20 Hz over 6 s
  EXPECT_EQ(h1.cars[1].plans + h2.cars[1].plans, full.cars[1].plans);
  EXPECT_GT(full.cars[1].progress, 15.0);
}

// Two clean laps alone: every shipped track and two tracks it has never seen (synthetic, one
// clockwise without a race line CSV on a coarser map), lap times near the line's own profile.
void ExpectTwoCleanLaps(const TrackModel& track) {
  const VehicleParams vp;
  const RaceLine line = FrenetLine(track, vp);
  const FrenetPlanner planner(track, line, vp);
  Race race(track, line, Lut(), vp);
  const CarStart start = Race::OnLine(line, 0.0, 0.0, 0.0);
  const RaceSnapshot s0 = race.Start(std::span<const CarStart>(&start, 1), 1);
  RolloutConfig cfg;
  cfg.duration = 2 * track.length() / 2.0 + 10.0;
  cfg.stop_after_laps = 2;
  cfg.lidar_hz = 1.0;
  cfg.frenet[0] = &planner;
  const AgentParams a = DefaultAgent();
  const RolloutResult r = race.Run(s0, std::span<const AgentParams>(&a, 1), cfg);
  ASSERT_EQ(r.cars[0].lap_times.size(), 2u) << track.name() << " collision " << r.cars[0].collision << " at "
                                            << r.cars[0].collision_time;
  EXPECT_FALSE(r.cars[0].collision) << track.name();
  const double profile = ProfileLapTime(line);
  std::printf("%s: laps %.2f %.2f s (line profile %.2f s), fallback plans %d/%d\n", track.name().c_str(),
              r.cars[0].lap_times[0], r.cars[0].lap_times[1], profile, r.cars[0].infeasible_plans, r.cars[0].plans);
  // The first lap starts standing; the second is flying.
  EXPECT_LE(r.cars[0].lap_times[1], 1.10 * profile) << track.name();
  EXPECT_GE(r.cars[0].lap_times[1], 0.97 * profile) << track.name();
}

TEST(FrenetPlannerTest, TwoCleanLapsOnEveryShippedTrack) {
  for (const char* name : {"Spielberg", "MoscowRaceway", "Monza", "Oschersleben"}) {
    ExpectTwoCleanLaps(TrackModel::Load(testing::TrackDir(name)));
  }
}

TEST(FrenetPlannerTest, TwoCleanLapsOnTracksItHasNeverSeen) {
  const auto dir = testing::MakeTempDir("frenet_unseen");
  testing::SyntheticTrackSpec a;
  a.name = "Lobes";
  a.raceline_speed = 7.0;
  ExpectTwoCleanLaps(TrackModel::Load(testing::WriteSyntheticTrack(dir, a)));
  ExpectTwoCleanLaps(TrackModel::Load(testing::WriteSyntheticTrack(dir, testing::UnseenNoLineSpec())));
}

}  // namespace
}  // namespace gtos