#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "common/control/pure_pursuit.h"
#include "common/core/error.h"
#include "common/sim/world.h"
#include "tests/support/synthetic_track.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

const TrackModel& Spielberg() {
  static const TrackModel t = TrackModel::Load(testing::TrackDir("Spielberg"));
  return t;
}

// Two cars on the race line, driven by pure pursuit; returns a digest of states and scans.
struct Trace {
  std::vector<WorldState> states;
  std::vector<std::vector<float>> scans;
};

Trace Drive(World* world, int steps, const WorldState* from = nullptr) {
  const TrackModel& t = world->track();
  const PurePursuit pp(t.raceline(), PurePursuitConfig{0.6, 0.1, 2.0, 0.7});
  PurePursuitMemory mem[2];
  Trace tr;
  if (from) world->Restore(*from);
  for (int k = 0; k < steps; ++k) {
    CarCommand cmd[2];
    for (int c = 0; c < 2; ++c) cmd[c] = pp.Act(world->state().cars[c].x, &mem[c]);
    world->Step(cmd);
    tr.states.push_back(world->Snapshot());
    const auto s0 = world->Scan(0), s1 = world->Scan(1);
    std::vector<float> both(s0.begin(), s0.end());
    both.insert(both.end(), s1.begin(), s1.end());
    tr.scans.push_back(std::move(both));
  }
  return tr;
}

// Field by field (padding bytes are not part of the state). Doubles compare equal only when
// identical (no NaNs occur).
bool SameBits(const WorldState& a, const WorldState& b) { return a == b; }

void TwoCarStart(World* world, std::uint64_t seed) {
  CarStart s[2];
  world->track().PoseAt(20.0, &s[0].x, &s[0].y, &s[0].yaw);
  world->track().PoseAt(24.0, &s[1].x, &s[1].y, &s[1].yaw);
  s[0].v = 3.0;
  s[1].v = 2.0;
  world->Reset(s, seed);
}

TEST(WorldTest, SameSeedGivesBitwiseIdenticalRuns) {
  World a(Spielberg(), VehicleParams{}), b(Spielberg(), VehicleParams{});
  TwoCarStart(&a, 5);
  TwoCarStart(&b, 5);
  const Trace ta = Drive(&a, 300), tb = Drive(&b, 300);
  for (std::size_t k = 0; k < ta.states.size(); ++k) {
    ASSERT_TRUE(SameBits(ta.states[k], tb.states[k])) << k;
    ASSERT_EQ(ta.scans[k], tb.scans[k]) << k;
  }
  // Another seed changes the LiDAR noise, not the dynamics.
  World c(Spielberg(), VehicleParams{});
  TwoCarStart(&c, 6);
  const Trace tc = Drive(&c, 10);
  EXPECT_NE(tc.scans[5], ta.scans[5]);
}

TEST(WorldTest, SnapshotRestoreGivesBitwiseIdenticalContinuations) {
  World w(Spielberg(), VehicleParams{});
  TwoCarStart(&w, 9);
  Drive(&w, 150);
  const WorldState snap = w.Snapshot();
  const Trace first = Drive(&w, 200);
  const Trace again = Drive(&w, 200, &snap);
  ASSERT_EQ(first.states.size(), again.states.size());
  for (std::size_t k = 0; k < first.states.size(); ++k) {
    ASSERT_TRUE(SameBits(first.states[k], again.states[k])) << k;
    ASSERT_EQ(first.scans[k], again.scans[k]) << k;
  }
  // A restored world's scan equals the scan taken at that step originally.
  w.Restore(first.states[50]);
  const auto s0 = w.Scan(0);
  EXPECT_TRUE(std::equal(s0.begin(), s0.end(), first.scans[50].begin()));
}

TEST(WorldTest, LapTimeOfAConstantSpeedCircuitIsLengthOverSpeed) {
  // On a round synthetic loop with a kinematic speed, laps are counted along the reference line.
  const auto dir = testing::MakeTempDir("lap");
  testing::SyntheticTrackSpec spec;
  spec.wobble = 0.0;
  spec.aspect = 1.0;
  spec.radius = 10.0;
  const TrackModel t = TrackModel::Load(testing::WriteSyntheticTrack(dir, spec));
  World w(t, VehicleParams{});
  CarStart s;
  t.PoseAt(0.0, &s.x, &s.y, &s.yaw);
  s.v = 2.0;
  w.Reset(std::span<const CarStart>(&s, 1), 1);
  const PurePursuit pp(t.raceline(), PurePursuitConfig{0.6, 0.1, 2.0, 0.5});  // 0.5 * 4 m/s
  PurePursuitMemory mem;
  std::vector<double> laps;
  StepEvents ev;
  for (int k = 0; k < 10000 && laps.size() < 2; ++k) {
    const CarCommand cmd = pp.Act(w.state().cars[0].x, &mem);
    w.Step(std::span<const CarCommand>(&cmd, 1), &ev);
    if (ev.lap_completed[0]) laps.push_back(ev.lap_time[0]);
  }
  ASSERT_EQ(laps.size(), 2u);
  EXPECT_FALSE(w.state().cars[0].crashed);
  // The second lap is at a steady 2 m/s along a line the car follows within centimetres.
  EXPECT_NEAR(laps[1], t.length() / 2.0, 0.01 * t.length() / 2.0);
  EXPECT_NEAR(laps[0], t.length() / 2.0, 0.01 * t.length() / 2.0);  // v0 = 2: no start-up
}

TEST(WorldTest, CollisionsAreReportedAndStopTheCar) {
  const TrackModel& t = Spielberg();
  World w(t, VehicleParams{});
  CarStart s[2];
  t.PoseAt(30.0, &s[0].x, &s[0].y, &s[0].yaw);
  t.PoseAt(31.0, &s[1].x, &s[1].y, &s[1].yaw);
  s[0].v = 5.0;  // runs into the standing car ahead
  w.Reset(s, 1);
  StepEvents ev;
  bool hit = false;
  for (int k = 0; k < 100 && !hit; ++k) {
    const CarCommand cmd[2] = {{0.0, 5.0}, {0.0, 0.0}};
    w.Step(cmd, &ev);
    hit = ev.collided[0];
  }
  ASSERT_TRUE(hit);
  const CarState& a = w.state().cars[0];
  const CarState& b = w.state().cars[1];
  EXPECT_EQ(a.collision, CollisionKind::kCar);
  EXPECT_EQ(a.collided_with, 1);
  EXPECT_EQ(b.collision, CollisionKind::kCar);
  EXPECT_EQ(b.collided_with, 0);
  EXPECT_TRUE(a.crashed);
  EXPECT_EQ(a.x[kV], 0.0);
  const WorldState before = w.Snapshot();
  const CarCommand cmd[2] = {{0.0, 5.0}, {0.0, 5.0}};
  w.Step(cmd);
  EXPECT_EQ(w.state().cars[0].x, before.cars[0].x);  // frozen

  // Driving straight off the line into the wall.
  World w2(t, VehicleParams{});
  CarStart one;
  t.PoseAt(100.0, &one.x, &one.y, &one.yaw);
  one.yaw += 0.5;
  one.v = 3.0;
  w2.Reset(std::span<const CarStart>(&one, 1), 1);
  for (int k = 0; k < 300 && !w2.state().cars[0].crashed; ++k) {
    const CarCommand c{0.0, 3.0};
    w2.Step(std::span<const CarCommand>(&c, 1));
  }
  EXPECT_EQ(w2.state().cars[0].collision, CollisionKind::kWall);
  EXPECT_EQ(w2.state().cars[0].collided_with, -1);
}

TEST(WorldTest, BadStartsAreRejected) {
  const TrackModel& t = Spielberg();
  World w(t, VehicleParams{});
  CarStart s;
  t.PoseAt(0.0, &s.x, &s.y, &s.yaw);
  CarStart off = s;
  off.x += 5.0 * -std::sin(s.yaw);
  off.y += 5.0 * std::cos(s.yaw);
  EXPECT_THROW(w.Reset(std::span<const CarStart>(&off, 1), 1), Error);
  const CarStart two[2] = {s, s};
  try {
    w.Reset(two, 1);
    FAIL() << "overlapping starts accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("start overlapping"), std::string::npos);
  }
}

}  // namespace
}  // namespace gtos
