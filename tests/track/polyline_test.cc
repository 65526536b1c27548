#include <gtest/gtest.h>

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
