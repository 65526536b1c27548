#include <gtest/gtest.h>

#include <limits>

#include <cmath>

#include "common/core/angles.h"
#include "common/core/random.h"
#include "common/sim/collision.h"
#include "common/track/track.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

TEST(CollisionTest, RectangleOverlapAnalyticCases) {
  const OrientedBox a{0, 0, 0, 0.58, 0.31};
  EXPECT_TRUE(BoxesOverlap(a, OrientedBox{0.57, 0, 0, 0.58, 0.31}));
  EXPECT_FALSE(BoxesOverlap(a, OrientedBox{0.59, 0, 0, 0.58, 0.31}));   // nose to tail, 1 cm gap
  EXPECT_FALSE(BoxesOverlap(a, OrientedBox{0, 0.32, 0, 0.58, 0.31}));   // side by side
  EXPECT_TRUE(BoxesOverlap(a, OrientedBox{0, 0.30, 0, 0.58, 0.31}));
  // Rotated 90 degrees: b's half-length 0.29 now lies along y.
  EXPECT_FALSE(BoxesOverlap(a, OrientedBox{0, 0.155 + 0.29 + 0.01, kPi / 2, 0.58, 0.31}));
  EXPECT_TRUE(BoxesOverlap(a, OrientedBox{0, 0.155 + 0.29 - 0.01, kPi / 2, 0.58, 0.31}));
  // 45 degrees, corner toward a's front face: the corner reaches 0.29 + diagonal projection.
  const double reach = 0.5 * (0.58 + 0.31) / std::sqrt(2.0);
  EXPECT_FALSE(BoxesOverlap(a, OrientedBox{0.29 + reach + 0.01, 0, kPi / 4, 0.58, 0.31}));
  EXPECT_TRUE(BoxesOverlap(a, OrientedBox{0.29 + reach - 0.01, 0, kPi / 4, 0.58, 0.31}));
}

TEST(CollisionTest, FootprintAgainstAWall) {
  // A wall: column 100 of a 200 x 100 grid at 0.05 m (cell centres at x = 5.025).
  const int w = 200, h = 100;
  std::vector<std::uint8_t> occ(w * h, 0);
  for (int r = 0; r < h; ++r) occ[r * w + 100] = 1;
  const OccupancyMap m = OccupancyMap::FromGrid(w, h, 0.05, 0.0, 0.0, 0.0, occ);
  // Nose toward the wall: the front face at x + 0.29.
  EXPECT_FALSE(BoxHitsMap(m, OrientedBox{5.025 - 0.29 - 0.01, 2.5, 0.0, 0.58, 0.31}));
  EXPECT_TRUE(BoxHitsMap(m, OrientedBox{5.025 - 0.29 + 0.01, 2.5, 0.0, 0.58, 0.31}));
  // Side toward the wall.
  EXPECT_FALSE(BoxHitsMap(m, OrientedBox{5.025 - 0.155 - 0.01, 2.5, kPi / 2, 0.58, 0.31}));
  EXPECT_TRUE(BoxHitsMap(m, OrientedBox{5.025 - 0.155 + 0.01, 2.5, kPi / 2, 0.58, 0.31}));
  // Far away: the distance-transform fast path.
  EXPECT_FALSE(BoxHitsMap(m, OrientedBox{2.0, 2.5, 0.3, 0.58, 0.31}));
  // Partly off the map.
  EXPECT_TRUE(BoxHitsMap(m, OrientedBox{0.1, 2.5, 0.0, 0.58, 0.31}));
  // A diverged state (non-finite yaw or position, as the single-track model reaches when driven
  // backwards fast) is a crash, never a read outside the map.
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  for (const OrientedBox& b : {OrientedBox{2.0, 2.5, inf, 0.58, 0.31}, OrientedBox{2.0, 2.5, nan, 0.58, 0.31},
                               OrientedBox{nan, 2.5, 0.0, 0.58, 0.31}, OrientedBox{2.0, -inf, 0.0, 0.58, 0.31}}) {
    EXPECT_TRUE(BoxHitsMap(m, b));
    EXPECT_TRUE(BoxHitsMapExact(m, b));
  }
}

// The shortcuts of BoxHitsMap (clearance at the centre, covering circles, cells skipped by their
// clearance) and the pretest of PathHitsMap never change an answer: on every shipped track, at
// random poses around the corridor and across its walls, with the car's footprint and the
// planner's grown one, they agree with the cell-by-cell reference at every pose.
TEST(CollisionTest, FastFootprintTestsAgreeWithTheExactOneOnRandomPoses) {
  for (const char* name : {"Spielberg", "MoscowRaceway", "Monza", "Oschersleben"}) {
    const TrackModel track = TrackModel::Load(testing::TrackDir(name));
    const OccupancyMap& map = track.map();
    const ClosedPolyline& line = track.centerline().line;
    Rng rng(42);
    int hits = 0, misses = 0, path_hits = 0, path_misses = 0;
    for (int i = 0; i < 6000; ++i) {
      const double s = rng.Uniform(0.0, line.length());
      double cx, cy;
      line.PointAt(s, &cx, &cy);
      const double h = line.HeadingAt(s);
      const double d = rng.Uniform(-2.5, 2.5);
      const double yaw = rng.Uniform(-kPi, kPi);
      const double grow = i % 2 ? 0.4 : 0.0;
      const OrientedBox box{cx - std::sin(h) * d, cy + std::cos(h) * d, yaw, 0.58 + grow, 0.31 + grow};
      const bool exact = BoxHitsMapExact(map, box);
      ASSERT_EQ(BoxHitsMap(map, box), exact) << name << " pose " << i;
      (exact ? hits : misses) += 1;
      // A path of 20 poses along an arc from this pose, as the planner samples them.
      double px[20], py[20], pyaw[20];
      const double kappa = rng.Uniform(-0.8, 0.8), step = rng.Uniform(0.05, 0.2);
      for (int j = 0; j < 20; ++j) {
        pyaw[j] = yaw + kappa * step * j;
        px[j] = j == 0 ? box.x : px[j - 1] + step * std::cos(pyaw[j - 1]);
        py[j] = j == 0 ? box.y : py[j - 1] + step * std::sin(pyaw[j - 1]);
      }
      const int first = i % 3 == 0 ? 7 : 1;
      bool any = false;
      for (int j = first; j < 20 && !any; ++j) {
        any = BoxHitsMapExact(map, OrientedBox{px[j], py[j], pyaw[j], box.length, box.width});
      }
      ASSERT_EQ(PathHitsMap(map, px, py, pyaw, first, 20, box.length, box.width), any) << name << " path " << i;
      (any ? path_hits : path_misses) += 1;
    }
    // Both answers occur often: the test exercises contact and clearance.
    EXPECT_GT(hits, 600) << name;
    EXPECT_GT(misses, 600) << name;
    EXPECT_GT(path_hits, 600) << name;
    EXPECT_GT(path_misses, 600) << name;
  }
  // At and beyond the map's edge (which the distance transform does not see): a map without walls.
  const std::vector<std::uint8_t> none(100 * 80, 0);
  const OccupancyMap open = OccupancyMap::FromGrid(100, 80, 0.05, 0.0, 0.0, 0.3, none);
  Rng rng(3);
  int edge_hits = 0;
  for (int i = 0; i < 4000; ++i) {
    const OrientedBox box{rng.Uniform(-1.0, 5.0), rng.Uniform(-1.0, 5.0), rng.Uniform(-kPi, kPi), 0.58, 0.31};
    const bool exact = BoxHitsMapExact(open, box);
    ASSERT_EQ(BoxHitsMap(open, box), exact) << i;
    const double px[2] = {box.x, box.x}, py[2] = {box.y, box.y}, pyaw[2] = {box.yaw, box.yaw};
    ASSERT_EQ(PathHitsMap(open, px, py, pyaw, 1, 2, box.length, box.width), exact) << i;
    edge_hits += exact;
  }
  EXPECT_GT(edge_hits, 1000);
  EXPECT_LT(edge_hits, 3900);
  // Scattered obstacle cells on maps finer and much coarser than the car (0.25 m cells: a cell
  // centre can be farther from a point than the footprint's half width), rotated origins.
  for (double res : {0.03, 0.25}) {
    Rng g(static_cast<std::uint64_t>(res * 1000));
    const int w = 160, h = 120;
    std::vector<std::uint8_t> occ(w * h, 0);
    const double density = res < 0.1 ? 0.001 : 0.04;  // some boxes touch obstacles, some not
    for (auto& o : occ) o = g.Uniform() < density ? 1 : 0;
    const OccupancyMap m = OccupancyMap::FromGrid(w, h, res, -1.0, 2.0, 0.4, occ);
    int hits = 0, paths = 0;
    for (int i = 0; i < 4000; ++i) {
      double px[12], py[12], pyaw[12];
      const double grow = i % 2 ? 0.4 : 0.0;
      double u = g.Uniform(0.0, w * res), v = g.Uniform(0.0, h * res);
      px[0] = -1.0 + std::cos(0.4) * u - std::sin(0.4) * v;
      py[0] = 2.0 + std::sin(0.4) * u + std::cos(0.4) * v;
      pyaw[0] = g.Uniform(-kPi, kPi);
      for (int j = 1; j < 12; ++j) {
        pyaw[j] = pyaw[j - 1] + g.Uniform(-0.1, 0.1);
        px[j] = px[j - 1] + 0.1 * std::cos(pyaw[j]);
        py[j] = py[j - 1] + 0.1 * std::sin(pyaw[j]);
      }
      const OrientedBox box{px[0], py[0], pyaw[0], 0.58 + grow, 0.31 + grow};
      const bool exact = BoxHitsMapExact(m, box);
      ASSERT_EQ(BoxHitsMap(m, box), exact) << res << " " << i;
      hits += exact;
      bool any = false;
      for (int j = 1; j < 12 && !any; ++j) any = BoxHitsMapExact(m, OrientedBox{px[j], py[j], pyaw[j], box.length, box.width});
      ASSERT_EQ(PathHitsMap(m, px, py, pyaw, 1, 12, box.length, box.width), any) << res << " path " << i;
      paths += any;
    }
    EXPECT_GT(hits, 400) << res;
    EXPECT_LT(hits, 3600) << res;
    EXPECT_GT(paths, 400) << res;
    EXPECT_LT(paths, 3600) << res;
  }
}

}  // namespace
}  // namespace gtos
