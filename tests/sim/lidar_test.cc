#include <gtest/gtest.h>

#include <cmath>

#include "common/core/angles.h"
#include "common/core/random.h"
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

// Scan poses around a track: on the race line, moved up to 1 m aside, heading +-0.5 rad off.
struct TrackPose {
  double x, y, yaw;
};
std::vector<TrackPose> PosesAround(const TrackModel& track, int n, std::uint64_t seed) {
  Rng rng(seed);
  const RaceLine& rl = track.raceline();
  std::vector<TrackPose> out;
  for (int k = 0; k < n; ++k) {
    const double s = rng.Uniform(0.0, rl.line.length());
    double x, y;
    rl.line.PointAt(s, &x, &y);
    const double h = rl.line.HeadingAt(s), d = rng.Uniform(-1.0, 1.0);
    out.push_back(TrackPose{x - std::sin(h) * d, y + std::cos(h) * d, h + rng.Uniform(-0.5, 0.5)});
  }
  return out;
}

// Each beam's range is the same float whichever kernel marches it and whichever beams are
// scanned with it: the AVX-512 kernel (where compiled in) against the portable one, full scans
// and beam ranges, bitwise.
TEST(LidarTest, KernelsAndBeamRangesGiveBitwiseTheSameRanges) {
  std::printf("vector kernel compiled in: %s\n", Lidar::HasVectorKernel() ? "AVX-512" : "no (portable only)");
  const Lidar lidar;
  Rng rng(9);
  for (const char* name : {"Spielberg", "Oschersleben", "Monza", "MoscowRaceway"}) {
    const TrackModel track = TrackModel::Load(testing::TrackDir(name));
    std::vector<float> fast(1080), portable(1080), part(1080);
    int max_range_beams = 0;
    for (const TrackPose& p : PosesAround(track, 150, 4)) {
      lidar.ScanMap(track.map(), p.x, p.y, p.yaw, fast);
      lidar.ScanMapPortable(track.map(), p.x, p.y, p.yaw, 0, 1080, portable);
      ASSERT_EQ(fast, portable) << name;
      const int a = static_cast<int>(rng.UniformInt(1080)), b = static_cast<int>(rng.UniformInt(1081));
      const int first = std::min(a, b), last = std::max(a, b);
      std::fill(part.begin(), part.end(), -7.0f);
      lidar.ScanMapBeams(track.map(), p.x, p.y, p.yaw, first, last, part);
      for (int i = 0; i < 1080; ++i) ASSERT_EQ(part[i], i >= first && i < last ? fast[i] : -7.0f) << name << " " << i;
      for (float r : fast) max_range_beams += r == 30.0f;
    }
    EXPECT_GT(max_range_beams, 0) << name;  // long beams (30 m) occur, not only short ones
  }
  // The beams with cos(angle) > 0: |angle| < pi/2, contiguous.
  for (int i = 0; i < lidar.beams(); ++i) {
    EXPECT_EQ(i >= lidar.forward_begin() && i < lidar.forward_end(), std::cos(lidar.BeamAngle(i)) > 0.0) << i;
  }
  EXPECT_EQ(lidar.forward_end() - lidar.forward_begin(), 722);
}

// The pruned time-to-collision query equals, bitwise, the minimum over the full scan (map, other
// cars, noise) of r / (v cos(angle)) over the beams with v cos(angle) > 0, capped at tau_max:
// both kernels, with and without noise, near walls, with cars beside and ahead.
TEST(LidarTest, MinTimeToCollisionEqualsTheMinimumOverTheFullScan) {
  auto reference = [](const Lidar& l, std::span<const float> r, double v, double tau_max) {
    double t = tau_max;
    if (v > 0.0) {
      for (int b = 0; b < l.beams(); ++b) {
        const double rdot = v * l.BeamCos(b);
        if (rdot > 0.0) t = std::min(t, r[b] / rdot);
      }
    }
    return t;
  };
  Rng rng(21);
  int below_cap = 0, from_box = 0, cases = 0;
  for (const char* name : {"Spielberg", "Oschersleben"}) {
    const TrackModel track = TrackModel::Load(testing::TrackDir(name));
    for (double noise : {0.01, 0.0}) {
      LidarConfig cfg;
      cfg.noise_std = noise;
      const Lidar lidar(cfg);
      std::vector<float> full(1080), scratch(1080), no_box(1080);
      for (const TrackPose& p : PosesAround(track, 150, noise > 0 ? 5 : 6)) {
        // Another car 0.5-6 m away in a random direction within +-100 degrees of the heading.
        const double a = p.yaw + rng.Uniform(-1.75, 1.75), dist = rng.Uniform(0.5, 6.0);
        const OrientedBox other{p.x + dist * std::cos(a), p.y + dist * std::sin(a), rng.Uniform(-kPi, kPi), 0.58, 0.31};
        const std::uint64_t seed = rng.NextU64();
        lidar.ScanMap(track.map(), p.x, p.y, p.yaw, full);
        no_box = full;
        lidar.CastBoxes(p.x, p.y, p.yaw, std::span<const OrientedBox>(&other, 1), full);
        lidar.AddNoise(seed, full);
        lidar.AddNoise(seed, no_box);
        for (double v : {-1.0, 0.0, 0.4, 3.0, 8.0}) {
          for (double tau_max : {10.0, 0.05, 1e6}) {
            const double want = reference(lidar, full, v, tau_max);
            const double fast = lidar.MinTimeToCollision(track.map(), p.x, p.y, p.yaw, v,
                                                         std::span<const OrientedBox>(&other, 1), seed, tau_max, scratch);
            const double portable = lidar.MinTimeToCollisionPortable(
                track.map(), p.x, p.y, p.yaw, v, std::span<const OrientedBox>(&other, 1), seed, tau_max, scratch);
            ASSERT_EQ(fast, want) << name << " v " << v << " tau_max " << tau_max;
            ASSERT_EQ(portable, want) << name << " v " << v << " tau_max " << tau_max;
            ++cases;
            below_cap += want < tau_max;
            from_box += want < reference(lidar, no_box, v, tau_max);
          }
        }
      }
    }
  }
  // Not vacuous: most minima are below the cap, and the other car sets hundreds of them.
  EXPECT_GT(below_cap, cases / 3);
  EXPECT_GT(from_box, 150);
}

}  // namespace
}  // namespace gtos
