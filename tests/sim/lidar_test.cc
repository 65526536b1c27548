#include <gtest/gtest.h>

#include <cmath>

#include "common/core/angles.h"
#include "common/sim/lidar.h"
#include "common/track/track.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

// A closed square room: walls of one-cell thickness on the border of a 200 x 200 grid at
// 0.05 m/cell, origin (0, 0). Free cell centres span [0.075, 9.925] m.
OccupancyMap Room(double yaw = 0.0) {
  const int n = 200;
  std::vector<std::uint8_t> occ(n * n, 0);
  for (int i = 0; i < n; ++i) {
    occ[i] = occ[(n - 1) * n + i] = occ[i * n] = occ[i * n + n - 1] = 1;
  }
  return OccupancyMap::FromGrid(n, n, 0.05, 0.0, 0.0, yaw, occ);
}

TEST(LidarTest, RangesInABoxMatchGeometry) {
  const OccupancyMap room = Room();
  LidarConfig cfg;
  cfg.beams = 1081;
  cfg.fov = 3.0 * kPi / 2.0;
  cfg.noise_std = 0.0;
  const Lidar lidar(cfg);
  std::vector<float> r(cfg.beams);
  const double x = 4.0, y = 3.0;
  lidar.ScanMap(room, x, y, 0.0, r);
  // The wall cells' near faces are at 0.05 and 9.95 m. Sphere tracing stops in the first wall
  // cell, within a cell (0.05 m) beyond the face.
  for (int i = 0; i < cfg.beams; ++i) {
    const double a = lidar.BeamAngle(i);
    const double ca = std::cos(a), sa = std::sin(a);
    double t = 1e9;
    if (ca > 1e-9) t = std::min(t, (9.95 - x) / ca);
    if (ca < -1e-9) t = std::min(t, (0.05 - x) / ca);
    if (sa > 1e-9) t = std::min(t, (9.95 - y) / sa);
    if (sa < -1e-9) t = std::min(t, (0.05 - y) / sa);
    EXPECT_NEAR(r[i], t, 0.06 / std::max(0.3, std::max(std::fabs(ca), std::fabs(sa)))) << "beam " << i;
  }
  // Straight ahead, left, right: closed forms within a cell.
  EXPECT_NEAR(r[540], 9.95 - x, 0.05);       // 0 rad: +x wall
  EXPECT_NEAR(r[540 + 360], 9.95 - y, 0.05);  // +pi/2 (360 increments of pi/720): +y wall
  EXPECT_NEAR(r[540 - 360], y - 0.05, 0.05);  // -pi/2: -y wall
}

TEST(LidarTest, MaxRangeCapsOpenSpace) {
  const int n = 100;
  std::vector<std::uint8_t> occ(n * n, 0);
  occ[0] = 1;  // a single obstacle far away in the corner
  const OccupancyMap m = OccupancyMap::FromGrid(n, n, 1.0, 0.0, 0.0, 0.0, occ);
  LidarConfig cfg;
  cfg.noise_std = 0.0;
  cfg.max_range = 10.0;
  const Lidar lidar(cfg);
  std::vector<float> r(cfg.beams);
  lidar.ScanMap(m, 50.0, 50.0, 0.3, r);
  for (float v : r) EXPECT_FLOAT_EQ(v, 10.0f);
}

TEST(LidarTest, FastMatchesNaiveOnRealTracks) {
  for (const char* name : {"Spielberg", "Oschersleben"}) {
    const TrackModel track = TrackModel::Load(testing::TrackDir(name));
    LidarConfig cfg;
    cfg.noise_std = 0.0;
    const Lidar lidar(cfg);
    std::vector<float> fast(cfg.beams), naive(cfg.beams);
    const RaceLine& rl = track.raceline();
    int within = 0, within4 = 0, total = 0;
    for (int k = 0; k < 20; ++k) {
      const int i = k * rl.line.size() / 20;
      lidar.ScanMap(track.map(), rl.line.x()[i], rl.line.y()[i], rl.psi[i], fast);
      lidar.ScanMapNaive(track.map(), rl.line.x()[i], rl.line.y()[i], rl.psi[i], naive);
      for (int b = 0; b < cfg.beams; ++b) {
        ++total;
        if (std::fabs(fast[b] - naive[b]) <= 1.5 * track.map().resolution()) ++within;
        if (std::fabs(fast[b] - naive[b]) <= 4.0 * track.map().resolution()) ++within4;
      }
    }
    // Sphere tracing stops anywhere inside the first wall cell; the naive march at its face.
    // Grazing beams may differ more (a hair's difference in angle decides which wall is hit).
    EXPECT_GE(within, 0.95 * total) << name << ": " << within << "/" << total;
    EXPECT_GE(within4, 0.985 * total) << name << ": " << within4 << "/" << total;
  }
}

TEST(LidarTest, MapYawRotatesTheScan) {
  // The same room with a rotated origin: a pose rotated with it sees the same ranges.
  const OccupancyMap a = Room(0.0), b = Room(0.7);
  LidarConfig cfg;
  cfg.noise_std = 0.0;
  const Lidar lidar(cfg);
  std::vector<float> ra(cfg.beams), rb(cfg.beams);
  lidar.ScanMap(a, 4.0, 3.0, 0.2, ra);
  const double c = std::cos(0.7), s = std::sin(0.7);
  lidar.ScanMap(b, c * 4.0 - s * 3.0, s * 4.0 + c * 3.0, 0.9, rb);
  for (int i = 0; i < cfg.beams; ++i) EXPECT_NEAR(ra[i], rb[i], 1e-3) << i;
}

TEST(LidarTest, OtherCarIsRayCastAsARectangle) {
  const OccupancyMap room = Room();
  LidarConfig cfg;
  cfg.noise_std = 0.0;
  const Lidar lidar(cfg);
  std::vector<float> r(cfg.beams);
  lidar.ScanMap(room, 2.0, 5.0, 0.0, r);
  const OrientedBox car{5.0, 5.0, 0.0, 0.58, 0.31};
  lidar.CastBoxes(2.0, 5.0, 0.0, std::span<const OrientedBox>(&car, 1), r);
  // Straight ahead: the rear face at x = 5 - 0.29.
  const int mid = (cfg.beams - 1) / 2;
  EXPECT_NEAR(r[mid], 3.0 - 0.29, 1e-5);
  // Beam through the rear-left corner region: distance to the face x = 4.71 along the ray.
  for (int i = 0; i < cfg.beams; ++i) {
    const double a = lidar.BeamAngle(i);
    const double lateral = 2.71 * std::tan(a);
    if (std::fabs(a) < 1.0 && std::fabs(lateral) < 0.15) {
      EXPECT_NEAR(r[i], 2.71 / std::cos(a), 1e-4) << i;
    } else if (std::fabs(a) < 1.0 && std::fabs(lateral) > 0.2) {
      EXPECT_GT(r[i], 2.9) << i;  // passes the car, hits the far wall
    }
  }
  // A box behind the scanner is invisible (outside the fan).
  std::vector<float> r2(cfg.beams);
  lidar.ScanMap(room, 5.0, 5.0, 0.0, r2);
  std::vector<float> r3 = r2;
  const OrientedBox behind{3.0, 5.0, 0.0, 0.58, 0.31};
  lidar.CastBoxes(5.0, 5.0, 0.0, std::span<const OrientedBox>(&behind, 1), r3);
  EXPECT_EQ(r2, r3);
}

TEST(LidarTest, NoiseHasTheConfiguredSpreadAndIsSeeded) {
  const OccupancyMap room = Room();
  const Lidar lidar;  // sigma 0.01
  LidarConfig clean_cfg;
  clean_cfg.noise_std = 0.0;
  std::vector<float> clean(1080), a(1080), b(1080);
  lidar.ScanMap(room, 5.0, 5.0, 0.0, clean);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int rep = 0; rep < 50; ++rep) {
    a = clean;
    lidar.AddNoise(static_cast<std::uint64_t>(rep), a);
    for (int i = 0; i < 1080; ++i) {
      const double e = a[i] - clean[i];
      sum += e;
      sum2 += e * e;
      ++n;
    }
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4 * 0.01 / std::sqrt(n));
  EXPECT_NEAR(sd, 0.01, 0.0005);
  a = clean;
  b = clean;
  lidar.AddNoise(7, a);
  lidar.AddNoise(7, b);
  EXPECT_EQ(a, b);
  std::vector<float> c = clean;
  lidar.AddNoise(8, c);
  EXPECT_NE(a, c);
}

}  // namespace
}  // namespace gtos
