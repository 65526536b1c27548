#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "common/core/error.h"
#include "common/track/polyline.h"

namespace gtos {
namespace {

// Counter-clockwise 10 x 10 square starting at the origin.
ClosedPolyline Square() { return ClosedPolyline({0, 10, 10, 0}, {0, 0, 10, 10}); }

TEST(PolylineTest, LengthArcLengthAndClosingDuplicate) {
  const ClosedPolyline sq = Square();
  EXPECT_DOUBLE_EQ(sq.length(), 40.0);
  const ClosedPolyline dup({0, 10, 10, 0, 0}, {0, 0, 10, 10, 0});
  EXPECT_EQ(dup.size(), 4);
  EXPECT_DOUBLE_EQ(dup.length(), 40.0);
}

TEST(PolylineTest, ProjectionGivesSignedFrenetCoordinates) {
  const ClosedPolyline sq = Square();
  FrenetPoint f = sq.Project(3.0, 1.0);  // inside: left of the first edge (CCW)
  EXPECT_DOUBLE_EQ(f.s, 3.0);
  EXPECT_DOUBLE_EQ(f.d, 1.0);
  f = sq.Project(11.0, 4.0);  // outside the second edge: right
  EXPECT_DOUBLE_EQ(f.s, 14.0);
  EXPECT_DOUBLE_EQ(f.d, -1.0);
  f = sq.Project(-1.0, 5.0);  // last (closing) edge, s = 35
  EXPECT_DOUBLE_EQ(f.s, 35.0);
  EXPECT_DOUBLE_EQ(f.d, -1.0);
  // Local projection agrees with the global one.
  const FrenetPoint g = sq.ProjectNear(-1.0, 5.0, 0, 1);
  EXPECT_DOUBLE_EQ(g.s, 35.0);
}

// The reference projection: onto every segment in turn (tangents and lengths as the polyline
// computes them), keeping the first strict minimum of the squared distance.
FrenetPoint NaiveProject(const ClosedPolyline& p, double x, double y) {
  FrenetPoint best;
  double best_d2 = std::numeric_limits<double>::infinity();
  const int n = p.size();
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    const double len = p.segment_lengths()[i];
    const double tx = (p.x()[j] - p.x()[i]) / len, ty = (p.y()[j] - p.y()[i]) / len;
    const double ex = x - p.x()[i], ey = y - p.y()[i];
    const double t = std::clamp(ex * tx + ey * ty, 0.0, len);
    const double qx = ex - t * tx, qy = ey - t * ty;
    const double d2 = qx * qx + qy * qy;
    if (d2 < best_d2) {
      best_d2 = d2;
      best.segment = i;
      best.s = p.s()[i] + t;
      if (best.s >= p.length()) best.s -= p.length();
      const double d = std::sqrt(d2);
      best.d = tx * ey - ty * ex >= 0.0 ? d : -d;
    }
  }
  return best;
}

// Project searches blocks of segments (the nearest box first, far boxes skipped) and projects
// once: bit for bit the naive answer, on a wavy 700-point loop (22 blocks, uneven segments), at
// points equidistant from two segments in one block or blocks apart (the first must win), and
// the default point for a non-finite query.
TEST(PolylineTest, ProjectIsTheNaiveFirstNearestSegmentBitForBit) {
  std::vector<double> xs, ys;
  for (int i = 0; i < 700; ++i) {
    const double a = 2.0 * M_PI * (i + 0.3 * std::sin(0.7 * i)) / 700.0;
    const double r = 20.0 + 3.0 * std::sin(5.0 * a);
    xs.push_back(r * std::cos(a));
    ys.push_back(0.6 * r * std::sin(a));
  }
  const ClosedPolyline p(xs, ys);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-30.0, 30.0);
  for (int k = 0; k < 3000; ++k) {
    const double x = u(rng), y = u(rng);
    const FrenetPoint a = p.Project(x, y), b = NaiveProject(p, x, y);
    ASSERT_EQ(a.segment, b.segment) << x << " " << y;
    ASSERT_EQ(a.s, b.s);
    ASSERT_EQ(a.d, b.d);
  }
  const ClosedPolyline sq = Square();
  const FrenetPoint c = sq.Project(5.0, 5.0);  // all four edges at distance 5: the first
  EXPECT_EQ(c.segment, 0);
  EXPECT_EQ(NaiveProject(sq, 5.0, 5.0).segment, 0);
  // A 100 x 2 loop of unit segments: points on the middle line are equally near a bottom and a
  // top segment, blocks apart; the first (bottom) one wins, block pruning or not.
  std::vector<double> lx, ly;
  for (int i = 0; i < 100; ++i) lx.push_back(i), ly.push_back(0.0);
  for (int i = 100; i > 0; --i) lx.push_back(i), ly.push_back(2.0);
  const ClosedPolyline band(lx, ly);
  for (double x : {10.5, 20.25, 50.5, 70.75}) {
    const FrenetPoint a = band.Project(x, 1.0), b = NaiveProject(band, x, 1.0);
    EXPECT_EQ(a.segment, b.segment) << x;
    EXPECT_EQ(a.segment, static_cast<int>(x)) << x;
    EXPECT_EQ(a.s, b.s);
  }
  const FrenetPoint nan = sq.Project(std::nan(""), 1.0);
  EXPECT_EQ(nan.segment, 0);
  EXPECT_EQ(nan.s, 0.0);
}

TEST(PolylineTest, WrapAndDeltaAcrossTheStart) {
  const ClosedPolyline sq = Square();
  EXPECT_DOUBLE_EQ(sq.Wrap(-1.0), 39.0);
  EXPECT_DOUBLE_EQ(sq.Wrap(41.0), 1.0);
  EXPECT_DOUBLE_EQ(sq.Delta(39.0, 1.0), 2.0);
  EXPECT_DOUBLE_EQ(sq.Delta(1.0, 39.0), -2.0);
  double x, y;
  sq.PointAt(-2.0, &x, &y);
  EXPECT_DOUBLE_EQ(x, 0.0);
  EXPECT_DOUBLE_EQ(y, 2.0);
}

TEST(PolylineTest, RejectsDegenerateInput) {
  EXPECT_THROW(ClosedPolyline({0, 1}, {0, 1}), Error);
  EXPECT_THROW(ClosedPolyline({0, 1, 1, 2}, {0, 0, 0, 1}), Error);  // repeated point
}

}  // namespace
}  // namespace gtos
