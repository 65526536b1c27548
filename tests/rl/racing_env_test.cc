// The F1TENTH racing environment on Spielberg: the observation is the 1080-beam scan's every
// 13th beam, actions map onto the vehicle's command, and the reward, termination and time limit
// follow the table in racing_env.h (checked by driving: into a wall, one lap with pure pursuit,
// straight into the time limit). Also the Table 1 summary by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/control/pure_pursuit.h"
#include "common/control/solo_laps.h"
#include "common/rl/evaluate.h"
#include "common/rl/racing_env.h"
#include "tests/support/test_paths.h"

namespace gtos::rl {
namespace {

const TrackModel& Spielberg() {
  static const TrackModel t = TrackModel::Load(testing::TrackDir("Spielberg"));
  return t;
}

TEST(RacingEnv, ObservationIsEveryThirteenthBeamOfTheFullScan) {
  RacingEnvConfig c;
  c.noise_std = 0.0;
  RacingEnv env(Spielberg(), c);
  ASSERT_EQ(env.obs_dim(), 84);
  std::vector<float> obs(84);
  Rng rng(3);
  const CarStart start = env.DrawStart(&rng);
  env.ResetAt(start, 1, obs);
  LidarConfig full;
  full.noise_std = 0.0;
  const Lidar lidar(full);
  std::vector<float> ranges(1080);
  lidar.ScanMap(Spielberg().map(), start.x, start.y, start.yaw, ranges);
  for (int i = 0; i < 84; ++i) {
    EXPECT_NEAR(lidar.BeamAngle(13 * i), env.world().lidar().BeamAngle(i), 1e-12) << i;
    EXPECT_NEAR(obs[static_cast<std::size_t>(i)] * 30.0f, ranges[static_cast<std::size_t>(13 * i)], 2e-3f) << i;
    EXPECT_GE(obs[static_cast<std::size_t>(i)], 0.0f);
    EXPECT_LE(obs[static_cast<std::size_t>(i)], 1.0f);
  }
}

TEST(RacingEnv, ActionsMapOntoTheVehicleCommand) {
  RacingEnvConfig c;
  const RacingEnv cont(Spielberg(), c);
  EXPECT_FALSE(cont.action_space().discrete);
  const std::vector<float> lo{-1, -1}, mid{0, 0}, hi{1, 1};
  EXPECT_DOUBLE_EQ(cont.Command(0, lo).steer, -0.4189);
  EXPECT_DOUBLE_EQ(cont.Command(0, lo).speed, 0.0);  // no reverse: see racing_env.h
  EXPECT_DOUBLE_EQ(cont.Command(0, hi).steer, 0.4189);
  EXPECT_DOUBLE_EQ(cont.Command(0, hi).speed, 20.0);
  EXPECT_DOUBLE_EQ(cont.Command(0, mid).steer, 0.0);
  EXPECT_DOUBLE_EQ(cont.Command(0, mid).speed, 10.0);
  RacingEnvConfig v = c;  // a variant's narrower speed range
  v.speed_min = 2.0;
  v.speed_max = 8.0;
  const RacingEnv narrow(Spielberg(), v);
  EXPECT_DOUBLE_EQ(narrow.Command(0, lo).speed, 2.0);
  EXPECT_DOUBLE_EQ(narrow.Command(0, mid).speed, 5.0);
  EXPECT_DOUBLE_EQ(narrow.Command(0, hi).speed, 8.0);
  c.mode = RacingMode::kDiscrete;
  const RacingEnv disc(Spielberg(), c);
  EXPECT_EQ(disc.action_space().n, 3);
  EXPECT_DOUBLE_EQ(disc.Command(0, {}).steer, 0.3);
  EXPECT_DOUBLE_EQ(disc.Command(1, {}).steer, -0.3);
  EXPECT_DOUBLE_EQ(disc.Command(2, {}).steer, 0.0);
  EXPECT_DOUBLE_EQ(disc.Command(1, {}).speed, 5.0);
  EXPECT_DOUBLE_EQ(c.step_seconds(), 0.05);
}

TEST(RacingEnv, ACollisionEndsTheEpisodeWithoutReward) {
  RacingEnvConfig c;
  c.mode = RacingMode::kDiscrete;
  RacingEnv env(Spielberg(), c);
  env.Seed(1);
  std::vector<float> obs(84);
  env.Reset(obs);
  int steps = 0;
  StepResult r;
  for (; steps < 2000; ++steps) {
    r = env.Step(0, {}, obs);  // full left at 5 m/s: a 1 m radius circle on a 2.2 m wide track
    if (r.terminated || r.truncated) break;
    EXPECT_EQ(r.reward, 0.01);
  }
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_EQ(r.reward, 0.0);
  EXPECT_TRUE(env.info().collision);
  EXPECT_EQ(env.info().collision_kind, CollisionKind::kWall);
  EXPECT_LT(steps, 200);
}

// One lap with the demo's pure pursuit on the demo's line, commanded through the continuous
// action (the inverse of the affine map): every step 0.01, the last 0.01 + 40 − 0.1 · lap time.
TEST(RacingEnv, FinishingTheLapsPaysTheBonusLessTheTimePenalty) {
  RacingEnvConfig c;
  c.laps = 1;
  c.start_s_range = 0.0;
  c.start_d_range = 0.0;
  c.start_yaw_range = 0.0;
  RacingEnv env(Spielberg(), c);
  const VehicleParams vp;
  const RaceLine line = DriveLine(Spielberg(), vp, VelocityProfileOptions{8.0, 0.8}, 0.45);
  PurePursuitConfig pc;
  pc.model = true;
  pc.vehicle = vp;
  pc.delay = vp.steer_delay_steps * 0.01;
  pc.speed_scale = 0.8;
  const PurePursuit pursuit(line, pc);
  PurePursuitMemory mem;
  std::vector<float> obs(84), a(2);
  env.Seed(2);
  env.Reset(obs);
  StepResult r;
  int steps = 0;
  double total = 0.0;
  for (; steps < 5000; ++steps) {
    const CarCommand cmd = pursuit.Act(env.world().state().cars[0].x, &mem);
    a[0] = static_cast<float>(cmd.steer / 0.4189);
    a[1] = static_cast<float>((cmd.speed - 10.0) / 10.0);
    r = env.Step(0, a, obs);
    total += r.reward;
    if (r.terminated || r.truncated) break;
    EXPECT_EQ(r.reward, 0.01);
  }
  ASSERT_TRUE(env.info().finished) << "collision " << env.info().collision << " after " << steps << " steps";
  EXPECT_TRUE(r.terminated);
  const double lap = env.info().lap_times[0];
  EXPECT_GT(lap, 20.0);
  EXPECT_DOUBLE_EQ(env.info().race_time, lap);
  EXPECT_NEAR(r.reward, 0.01 + 40.0 - 0.1 * lap, 1e-12);
  // The episode lasted ceil(lap / 0.05) steps (the lap ends inside the last one).
  EXPECT_EQ(steps + 1, static_cast<int>(std::ceil(lap / 0.05 - 1e-9)));
}

// Reversing at 5 m/s with full steering spins the single-track model up (racing_env.h): the
// episode ends as a failure instead of the state running to infinity.
TEST(RacingEnv, ADivergingSpinEndsTheEpisode) {
  RacingEnvConfig c;
  c.mode = RacingMode::kDiscrete;
  c.discrete_speed = -5.0;
  RacingEnv env(Spielberg(), c);
  env.Seed(1);
  std::vector<float> obs(84);
  env.Reset(obs);
  StepResult r;
  int steps = 0;
  for (; steps < 400; ++steps) {
    r = env.Step(steps / 6 % 2, {}, obs);
    if (r.terminated || r.truncated) break;
  }
  EXPECT_TRUE(r.terminated);
  EXPECT_TRUE(env.info().collision);
  EXPECT_TRUE(env.info().diverged);  // within 0.1 s (measured: ψ̇ 142 rad/s in the second step)
  EXPECT_LE(steps, 1);
  const VehicleState& x = env.world().state().cars[0].x;
  for (double v : x) EXPECT_TRUE(std::isfinite(v));
}

TEST(RacingEnv, TheTimeLimitTruncates) {
  RacingEnvConfig c;
  c.mode = RacingMode::kDiscrete;
  c.time_limit = 0.5;
  RacingEnv env(Spielberg(), c);
  env.Seed(4);
  std::vector<float> obs(84);
  env.Reset(obs);
  StepResult r;
  int steps = 0;
  while (true) {
    r = env.Step(2, {}, obs);
    ++steps;
    if (r.terminated || r.truncated) break;
  }
  EXPECT_EQ(steps, 10);
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(r.reward, 0.01);
  EXPECT_TRUE(env.info().timed_out);
  // The automatic limit: 2 laps at 2 m/s + 10 s.
  EXPECT_NEAR(RacingEnvConfig{}.TimeLimit(Spielberg()), 2 * Spielberg().length() / 2.0 + 10.0, 1e-12);
}

TEST(RacingEnv, StartsArePerturbedWithinTheirRangesAndSeeded) {
  const RacingEnvConfig c;
  const RacingEnv env(Spielberg(), c);
  const ClosedPolyline& ref = env.start_line();
  // The start line keeps 0.45 m from the walls where the race line passes closer.
  EXPECT_GE(Spielberg().WallDistance(ref.x()[0], ref.y()[0]), 0.45 - 0.05);
  double max_d = 0.0, max_s = 0.0;
  for (int i = 0; i < 30; ++i) {
    const CarStart a = TrialStart(Spielberg(), c, 9, i), b = TrialStart(Spielberg(), c, 9, i);
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.yaw, b.yaw);
    const FrenetPoint f = ref.Project(a.x, a.y);
    const double s = f.s > ref.length() / 2 ? f.s - ref.length() : f.s;
    max_d = std::max(max_d, std::fabs(f.d));
    max_s = std::max(max_s, std::fabs(s));
    EXPECT_LE(std::fabs(a.yaw - ref.HeadingAt(f.s)), 0.05 + 1e-3);
    EXPECT_EQ(a.v, 0.0);
  }
  EXPECT_LE(max_d, 0.15 + 1e-6);
  EXPECT_GT(max_d, 0.05);  // they do differ
  EXPECT_LE(max_s, 1.0 + 1e-6);
  EXPECT_GT(max_s, 0.3);
  EXPECT_NE(TrialStart(Spielberg(), c, 9, 0).x, TrialStart(Spielberg(), c, 10, 0).x);
}

TEST(TrialSummary, MeanAndSampleSdOverSuccesses) {
  std::vector<TrialResult> t(4);
  t[0].success = true;
  t[0].race_time = 10.0;
  t[1].success = true;
  t[1].race_time = 12.0;
  t[2].success = false;
  t[2].race_time = 0.0;
  t[3].success = true;
  t[3].race_time = 14.0;
  const TrialSummary s = Summarize(t);
  EXPECT_EQ(s.trials, 4);
  EXPECT_EQ(s.successes, 3);
  EXPECT_DOUBLE_EQ(s.success_rate, 0.75);
  EXPECT_DOUBLE_EQ(s.time_mean, 12.0);
  EXPECT_DOUBLE_EQ(s.time_sd, 2.0);
  EXPECT_TRUE(Summarize({}).ToJson()["race_time_mean_s"].is_null());
}

}  // namespace
}  // namespace gtos::rl
