#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "common/core/random.h"
#include "common/planner/race_setup.h"
#include "common/planner/rollout.h"
#include "common/raceline/velocity_profile.h"
#include "tests/support/synthetic_track.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

const SpiralLut& Lut() { return SharedSpiralLut(testing::TestLutPath()); }

AgentParams Agent(std::array<double, 8> t) {
  AgentParams a;
  a.theta = t;
  return a;
}

AgentParams DefaultAgent() {
  return LoadAgentParams(std::filesystem::path(GTOS_DEPLOY_DIR) / "agents" / "default.yaml");
}

// f_res on a synthetic scene: a car driving straight at a wall at constant speed v sees the
// wall at distance D(t) on its centre beam, so each step's time to collision is D(t) / v (capped).
TEST(RolloutTest, TimeToCollisionOfACarDrivingAtAWall) {
  const int n = 200;  // 10 x 10 m room, walls one cell thick
  std::vector<std::uint8_t> occ(n * n, 0);
  for (int i = 0; i < n; ++i) occ[i] = occ[(n - 1) * n + i] = occ[i * n] = occ[i * n + n - 1] = 1;
  OccupancyMap map = OccupancyMap::FromGrid(n, n, 0.05, 0.0, 0.0, 0.0, occ);
  Centerline cl;
  cl.line = ClosedPolyline({2, 8, 8, 2}, {2, 2, 8, 8});
  cl.w_left.assign(4, 1.0);
  cl.w_right.assign(4, 1.0);
  const TrackModel room = TrackModel::FromParts("room", std::move(map), cl, std::nullopt);
  World w(room, VehicleParams{});
  const double v = 2.0;
  const CarStart s{1.0, 5.0, 0.0, v};
  w.Reset(std::span<const CarStart>(&s, 1), 3);
  const double tau_max = 3.0;
  double sum = 0.0, closed = 0.0;
  int steps = 0;
  for (int k = 0; k < 300; ++k) {
    const CarCommand cmd{0.0, v};  // a = kp (v - v) = 0: constant speed, straight
    w.Step(std::span<const CarCommand>(&cmd, 1));
    const double x = w.state().cars[0].x[kX];
    ASSERT_DOUBLE_EQ(w.state().cars[0].x[kV], v);
    const double ttc = StepTimeToCollision(w.lidar(), w.Scan(0), v, tau_max);
    const double want = std::min(tau_max, (9.95 - x) / v);  // the wall cells' face at x = 9.95
    // Within a cell plus 3 sigma of noise of the range, divided by v.
    EXPECT_NEAR(ttc, want, (0.05 + 0.03) / v) << k;
    sum += ttc;
    closed += want;
    ++steps;
  }
  EXPECT_NEAR(sum / steps, closed / steps, 0.04);
  // A standing (or reversing) car has no closing beam: tau_max.
  EXPECT_EQ(StepTimeToCollision(w.lidar(), w.Scan(0), 0.0, tau_max), tau_max);
  EXPECT_EQ(StepTimeToCollision(w.lidar(), w.Scan(0), -1.0, tau_max), tau_max);
}

// The rollout's f_res step (World::TimeToCollision: pruned, no full scan) is bitwise the minimum
// over the car's full scan, at every 40 Hz LiDAR step of a head-to-head segment on Spielberg.
TEST(RolloutTest, FresStepEqualsTheMinimumOverTheFullScanBitwise) {
  const TrackModel track = TrackModel::Load(testing::TrackDir("Spielberg"));
  const VehicleParams vp;
  const RaceLine line = PlannerLine(track, vp);
  Race race(track, line, Lut(), vp);
  const CarStart starts[2] = {Race::OnLine(line, 40.0, 0.0, 4.0), Race::OnLine(line, 45.0, 0.0, 4.0)};
  const RaceSnapshot s0 = race.Start(starts, 17);
  const AgentParams agents[2] = {DefaultAgent(), Agent({0.7, 5, 5, 5, 5, 5, 5, 5})};
  std::vector<WorldState> states;
  RolloutConfig cfg;
  race.Run(s0, agents, cfg, [&](const World& w, const RaceSnapshot&, const PlannerScratch&) {
    if (w.state().step % 10 == 0) states.push_back(w.state());
  });
  ASSERT_GT(states.size(), 70u);
  World world(track, vp);
  int below_cap = 0;
  for (const WorldState& st : states) {
    for (int car = 0; car < 2; ++car) {
      world.Restore(st);
      const double fast = LidarTimeToCollision(&world, car, cfg.tau_max);
      const double full = StepTimeToCollision(world.lidar(), world.Scan(car), st.cars[car].x[kV], cfg.tau_max);
      ASSERT_EQ(fast, full) << "step " << st.step << " car " << car;
      below_cap += full < cfg.tau_max;
    }
  }
  EXPECT_GT(below_cap, static_cast<int>(states.size()));
}

struct Loop {
  std::filesystem::path dir = testing::MakeTempDir("loop");
  TrackModel track = [&] {
    testing::SyntheticTrackSpec spec;
    spec.radius = 30.0;
    spec.wobble = 0.0;
    spec.aspect = 1.0;
    spec.raceline_speed = 7.0;
    spec.half_width = 1.4;
    spec.resolution = 0.08;
    return TrackModel::Load(testing::WriteSyntheticTrack(dir, spec));
  }();
  RaceLine line = PlannerLine(track, VehicleParams{});
};

Loop& L() {
  static Loop l;
  return l;
}

TEST(RolloutTest, AggFromProgressAndRolloutsAreDeterministic) {
  Loop& l = L();
  Race race(l.track, l.line, Lut());
  const CarStart starts[2] = {Race::OnLine(l.line, 0.0, 0.0, 3.0), Race::OnLine(l.line, 6.0, 0.0, 3.0)};
  const RaceSnapshot s0 = race.Start(starts, 11);
  const AgentParams agents[2] = {DefaultAgent(), Agent({0.6, 5, 5, 5, 5, 5, 5, 5})};
  RolloutConfig cfg;
  cfg.record_every = 1;
  const RolloutResult a = race.Run(s0, agents, cfg);
  const RolloutResult b = race.Run(s0, agents, cfg);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(a.end.world.cars[i].x, b.end.world.cars[i].x) << i;
    EXPECT_EQ(a.end.world.cars[i].progress, b.end.world.cars[i].progress) << i;
    EXPECT_TRUE(a.end.world.cars[i] == b.end.world.cars[i]) << i;
    EXPECT_TRUE(a.end.planners[i] == b.end.planners[i]) << i;
  }
  EXPECT_EQ(a.end.world.time, b.end.world.time);
  EXPECT_EQ(a.end.world.step, b.end.world.step);
  EXPECT_TRUE(a.end.start_offset == b.end.start_offset);
  ASSERT_TRUE(a.end == b.end);  // every field of the world and both planners
  EXPECT_EQ(a.cars[0].f_res, b.cars[0].f_res);
  // f_agg is the difference of the progress made, and progress is the integral of speed along
  // the line (the cars stay close to it): trapezoid over the recorded speeds.
  EXPECT_DOUBLE_EQ(a.cars[0].f_agg, a.cars[0].progress - a.cars[1].progress);
  EXPECT_DOUBLE_EQ(a.cars[1].f_agg, -a.cars[0].f_agg);
  for (int i = 0; i < 2; ++i) {
    double dist = 0.0;
    double prev_v = 3.0;
    for (const PoseSample& p : a.trajectories[i]) {
      dist += 0.5 * (prev_v + p.v) * 0.01;
      prev_v = p.v;
    }
    EXPECT_NEAR(a.cars[i].progress, dist, 0.03 * dist) << i;
  }
  EXPECT_GT(a.cars[0].f_agg, 0.0);  // gamma 1.0 vs 0.6
  // A segment's end seeds the next: two chained 4 s segments equal one 8 s segment.
  RolloutConfig half = cfg;
  half.duration = 4.0;
  half.record_every = 0;
  const RolloutResult h1 = race.Run(s0, agents, half);
  const RolloutResult h2 = race.Run(h1.end, agents, half);
  EXPECT_EQ(h2.end.world.step, a.end.world.step);
  EXPECT_EQ(h2.end.world.time, a.end.world.time);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(h2.end.world.cars[i].x, a.end.world.cars[i].x) << i;
    EXPECT_TRUE(h2.end.planners[i] == a.end.planners[i]) << i;
  }
  ASSERT_TRUE(h2.end.world == a.end.world);
  EXPECT_NEAR(h1.cars[0].progress + h2.cars[0].progress, a.cars[0].progress, 1e-9);
}

// A car driven by pure pursuit (RolloutConfig::pursuit: a planner of another kind) moves exactly
// as the same pure pursuit in a world of its own while nothing touches it (its commands depend on
// its state only), and a segment's end seeds the next (its memory is in the snapshot).
TEST(RolloutTest, APursuitCarDrivesAsItDoesAloneAndChainsAcrossSegments) {
  Loop& l = L();
  Race race(l.track, l.line, Lut());
  const CarStart starts[2] = {Race::OnLine(l.line, 0.0, 0.0, 3.0), Race::OnLine(l.line, 30.0, 0.0, 3.0)};
  const RaceSnapshot s0 = race.Start(starts, 5);
  PurePursuitConfig pc;
  pc.model = true;
  pc.delay = VehicleParams{}.steer_delay_steps * 0.01;
  pc.speed_scale = 0.9;
  const PurePursuit pursuit(l.line, pc);
  RolloutConfig cfg;
  cfg.duration = 4.0;
  cfg.record_every = 1;
  cfg.pursuit[1] = &pursuit;
  const AgentParams agents[2] = {Agent({0.6, 5, 5, 5, 5, 5, 5, 5}), DefaultAgent()};
  const RolloutResult r = race.Run(s0, agents, cfg);
  ASSERT_FALSE(r.cars[0].collision || r.cars[1].collision);
  World alone(l.track, VehicleParams{});
  alone.Reset(std::span<const CarStart>(&starts[1], 1), 5);
  PurePursuitMemory memory;
  StepEvents ev;
  for (int k = 0; k < 400; ++k) {
    const CarCommand c = pursuit.Act(alone.state().cars[0].x, &memory);
    alone.Step(std::span<const CarCommand>(&c, 1), &ev);
  }
  EXPECT_EQ(r.end.world.cars[1].x, alone.state().cars[0].x);
  EXPECT_EQ(r.end.pursuit[1], memory);
  EXPECT_GT(r.cars[1].progress, 10.0);  // it drives
  EXPECT_EQ(r.cars[1].plans, 0);        // and its lattice planner never ran
  // Two chained 2-s segments equal the 4-s one.
  RolloutConfig half = cfg;
  half.duration = 2.0;
  const RolloutResult h1 = race.Run(s0, agents, half);
  const RolloutResult h2 = race.Run(h1.end, agents, half);
  EXPECT_TRUE(h2.end == r.end);
}

TEST(RolloutTest, AggressiveOvertakesRestrainedFollows) {
  Loop& l = L();
  Race race(l.track, l.line, Lut());
  // A slow car (gamma 0.6) 5 m ahead.
  const CarStart starts[2] = {Race::OnLine(l.line, 0.0, 0.0, 4.0), Race::OnLine(l.line, 5.0, 0.0, 4.0)};
  const RaceSnapshot s0 = race.Start(starts, 5);
  const AgentParams slow = Agent({0.6, 5, 5, 5, 10, 10, 1, 5});
  RolloutConfig cfg;
  cfg.duration = 16.0;
  const AgentParams aggressive = Agent({1.0, 3, 3, 5, 3, 1, 10, 2});
  const AgentParams restrained = Agent({1.0, 5, 5, 10, 10, 10, 1, 10});
  const AgentParams pa[2] = {aggressive, slow};
  const RolloutResult ra = race.Run(s0, pa, cfg);
  const AgentParams pr[2] = {restrained, slow};
  const RolloutResult rr = race.Run(s0, pr, cfg);
  EXPECT_GE(ra.cars[0].overtakes, 1);
  EXPECT_GT(ra.gap_m, 0.0);
  EXPECT_EQ(rr.cars[0].overtakes, 0);
  EXPECT_LT(rr.gap_m, 0.0);
  EXPECT_FALSE(rr.cars[0].collision);
}

void ExpectTwoLapsWithinFifteenPercent(const TrackModel& track) {
  const VehicleParams vp;
  const RaceLine line = PlannerLine(track, vp);
  Race race(track, line, Lut(), vp);
  const CarStart start = Race::OnLine(line, 0.0, 0.0, 0.0);
  const RaceSnapshot s0 = race.Start(std::span<const CarStart>(&start, 1), 1);
  RolloutConfig cfg;
  cfg.duration = 2 * track.length() / 2.0 + 10.0;
  cfg.stop_after_laps = 2;
  cfg.lidar_hz = 1.0;
  const AgentParams a = DefaultAgent();
  const RolloutResult r = race.Run(s0, std::span<const AgentParams>(&a, 1), cfg);
  ASSERT_EQ(r.cars[0].lap_times.size(), 2u) << track.name();
  EXPECT_FALSE(r.cars[0].collision) << track.name();
  const double profile = ProfileLapTime(line);
  const double two = r.cars[0].lap_times[0] + r.cars[0].lap_times[1];
  EXPECT_LE(two, 1.15 * 2 * profile) << track.name() << ": " << two << " s vs " << 2 * profile;
}

TEST(RolloutTest, DefaultAgentDrivesTwoCleanLapsOnEveryShippedTrack) {
  for (const char* name : {"Spielberg", "MoscowRaceway", "Monza", "Oschersleben"}) {
    ExpectTwoLapsWithinFifteenPercent(TrackModel::Load(testing::TrackDir(name)));
  }
}

TEST(RolloutTest, DefaultAgentDrivesTwoCleanLapsOnUnseenTracks) {
  const auto dir = testing::MakeTempDir("unseen");
  testing::SyntheticTrackSpec a;
  a.name = "Lobes";
  a.raceline_speed = 7.0;
  ExpectTwoLapsWithinFifteenPercent(TrackModel::Load(testing::WriteSyntheticTrack(dir, a)));
  testing::SyntheticTrackSpec b;
  b.name = "NoLine";
  b.clockwise = true;
  b.with_raceline = false;
  b.lobes = 4;
  b.wobble = 0.12;
  ExpectTwoLapsWithinFifteenPercent(TrackModel::Load(testing::WriteSyntheticTrack(dir, b)));
}

TEST(RolloutTest, AtLeastEightyOfHundredRandomAgentsCompleteASoloLapOnSpielberg) {
  const TrackModel track = TrackModel::Load(testing::TrackDir("Spielberg"));
  const VehicleParams vp;
  const RaceLine line = PlannerLine(track, vp);
  Race race(track, line, Lut(), vp);
  const CarStart start = Race::OnLine(line, 0.0, 0.0, 0.0);
  const RaceSnapshot s0 = race.Start(std::span<const CarStart>(&start, 1), 1);
  Rng rng(2024);
  int completed = 0;
  for (int i = 0; i < 100; ++i) {
    AgentParams a;
    for (int d = 0; d < AgentParams::kDim; ++d) a.theta[d] = rng.Uniform(AgentParams::Lower(d), AgentParams::Upper(d));
    RolloutConfig cfg;
    cfg.duration = 200.0;
    cfg.stop_after_laps = 1;
    cfg.lidar_hz = 0.2;
    const RolloutResult r = race.Run(s0, std::span<const AgentParams>(&a, 1), cfg);
    if (r.cars[0].lap_times.size() == 1 && !r.cars[0].collision) ++completed;
  }
  RecordProperty("completed", completed);
  std::printf("random agents completing a solo lap on Spielberg: %d/100\n", completed);
  EXPECT_GE(completed, 80);
}

}  // namespace
}  // namespace gtos
