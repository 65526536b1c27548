// Parity with f1tenth_gym v0.2.1 (tests/data/golden, whose README says how): numbers from
// running the gym's own functions. Tolerances are those its README gives.
#include <gtest/gtest.h>

#include <cmath>

#include "common/core/angles.h"
#include "common/core/csv.h"
#include "common/sim/lidar.h"
#include "common/sim/vehicle.h"
#include "common/track/occupancy_map.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

NumericTable Golden(const char* file) {
  CsvOptions o;
  o.delimiter = ',';
  o.header_row = true;
  return ReadNumericCsv(testing::GoldenDir() / file, o);
}

TEST(GoldenTest, StDerivativesMatchTheGym) {
  const NumericTable t = Golden("st_derivatives.csv");
  ASSERT_EQ(t.rows(), 224u);
  const VehicleParams p;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    VehicleState x;
    for (int i = 0; i < kStateDim; ++i) x[i] = t.at(r, 2 + i);
    const VehicleInput u{t.at(r, 9), t.at(r, 10)};
    // The constraint functions give exactly the gym's effective inputs.
    EXPECT_EQ(SteeringConstraint(x[kDelta], u.steer_velocity, p), t.at(r, 11)) << "row " << r;
    EXPECT_EQ(AccelConstraint(x[kV], u.accel, p), t.at(r, 12)) << "row " << r;
    const VehicleState f = Derivative(x, u, p);
    for (int i = 0; i < kStateDim; ++i) {
      const double want = t.at(r, 13 + i);
      EXPECT_LE(std::fabs(f[i] - want), 1e-9 * std::max(1.0, std::fabs(want)))
          << "row " << r << " component " << i;
    }
    // d_delta, d_v, d_psi are copies and match exactly.
    EXPECT_EQ(f[kDelta], t.at(r, 15));
    EXPECT_EQ(f[kV], t.at(r, 16));
    EXPECT_EQ(f[kPsi], t.at(r, 17));
  }
}

TEST(GoldenTest, ClosedLoopRolloutsMatchTheGym) {
  const NumericTable t = Golden("racecar_rollouts.csv");
  ASSERT_EQ(t.rows(), 3600u);
  const VehicleParams p;
  double worst = 0.0;
  for (int scenario = 0; scenario < 6; ++scenario) {
    VehicleState x{};
    x[kV] = 3.0;
    SteerDelay delay;
    for (int k = 0; k < 600; ++k) {
      const std::size_t r = static_cast<std::size_t>(scenario * 600 + k);
      ASSERT_EQ(t.at(r, 0), scenario);
      ASSERT_EQ(t.at(r, 1), k);
      const double target = delay.Push(t.at(r, 3), p.steer_delay_steps);
      EXPECT_EQ(target, t.at(r, 12)) << "delayed steering, scenario " << scenario << " step " << k;
      const VehicleInput u = CommandToInput(target, t.at(r, 4), x, p);
      EXPECT_EQ(u.steer_velocity, t.at(r, 13));
      EXPECT_EQ(u.accel, t.at(r, 14));
      StepRk4(&x, u, 0.01, p);
      for (int i = 0; i < kStateDim; ++i) {
        const double want = t.at(r, 5 + i);
        const double err = i == kPsi ? std::fabs(WrapToPi(x[i] - want)) : std::fabs(x[i] - want);
        worst = std::max(worst, err);
        ASSERT_LE(err, 1e-6) << "scenario " << scenario << " step " << k << " component " << i;
      }
    }
  }
  // A port that follows the gym step by step lands far inside the suggested 1e-6.
  EXPECT_LE(worst, 1e-10);
}

struct ScanGolden {
  NumericTable table = Golden("spielberg_scans.csv");
  OccupancyMap gym_map = OccupancyMap::Load(testing::TrackDir("Spielberg") / "Spielberg_map.yaml",
                                            MapBinarization::kGym128);
};

const ScanGolden& Scans() {
  static const ScanGolden g;
  return g;
}

TEST(GoldenTest, GymReplicaScanReproducesTheGym) {
  const ScanGolden& g = Scans();
  ASSERT_EQ(g.table.rows(), 10u);
  std::vector<double> ranges(1080);
  int within_1e5 = 0, total = 0;
  for (std::size_t r = 0; r < g.table.rows(); ++r) {
    ScanGymReplica(g.gym_map, g.table.at(r, 2), g.table.at(r, 3), g.table.at(r, 4), 1080, 4.7, 30.0, ranges);
    for (int i = 0; i < 1080; ++i) {
      const double want = g.table.at(r, 5 + static_cast<std::size_t>(i));
      const double err = std::fabs(ranges[i] - want);
      ++total;
      if (err <= 1e-5) ++within_1e5;
      EXPECT_LE(err, g.gym_map.resolution()) << "pose " << r << " beam " << i;
    }
  }
  // GTOS keeps OpenCV's float32 distance transform (the gym's is float64): identical cells,
  // ranges equal to ~1e-6 m, so 1e-5 m instead of the README's 1e-9.
  EXPECT_GE(within_1e5, 0.999 * total) << within_1e5 << " of " << total;
}

// GTOS's own scan uses exact beam angles (a deliberate difference): the README's tolerance for
// exact angles applies. Checked with both the gym's binarisation and GTOS's default (ROS
// thresholds, which make the anti-aliased walls about a pixel thicker).
void CheckExactAngleParity(const OccupancyMap& map, double min_overall_1, double min_overall_2,
                           double min_pose_1) {
  const ScanGolden& g = Scans();
  const Lidar lidar;
  std::vector<float> ranges(1080);
  int w1 = 0, w2 = 0, total = 0;
  for (std::size_t r = 0; r < g.table.rows(); ++r) {
    lidar.ScanMap(map, g.table.at(r, 2), g.table.at(r, 3), g.table.at(r, 4), ranges);
    int pose_w1 = 0;
    for (int i = 0; i < 1080; ++i) {
      const double err = std::fabs(ranges[i] - g.table.at(r, 5 + static_cast<std::size_t>(i)));
      if (err <= map.resolution()) ++w1, ++pose_w1;
      if (err <= 2 * map.resolution()) ++w2;
      ++total;
    }
    EXPECT_GE(pose_w1, min_pose_1 * 1080) << "pose " << r;
  }
  EXPECT_GE(w1, min_overall_1 * total);
  EXPECT_GE(w2, min_overall_2 * total);
}

TEST(GoldenTest, FastScanMatchesTheGymWithinACell) {
  CheckExactAngleParity(Scans().gym_map, 0.90, 0.95, 0.85);
}

TEST(GoldenTest, FastScanOnRosBinarisationStaysClose) {
  const OccupancyMap ros = OccupancyMap::Load(testing::TrackDir("Spielberg") / "Spielberg_map.yaml");
  CheckExactAngleParity(ros, 0.85, 0.93, 0.75);
}

}  // namespace
}  // namespace gtos
