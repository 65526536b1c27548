#include <gtest/gtest.h>

#include <cmath>

#include "common/core/angles.h"
#include "common/sim/collision.h"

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
}

}  // namespace
}  // namespace gtos
