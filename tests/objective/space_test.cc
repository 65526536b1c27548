// The normalized Objective Space on hand-made populations: the scale is the sample standard
// deviation of each axis, an action moves V by exactly ε in normalized units (so by ε · scale in
// raw units), F⁻¹ returns the nearest point of P_no (not of P_all), the opponent is located over
// the same set, raw units leave V as measured, and objective_space.json round-trips bit for bit.
#include "common/objective/space.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/core/error.h"
#include "common/io/atomic_file.h"
#include "tests/support/test_paths.h"

namespace gtos::objective {
namespace {

// Four points: f_agg in metres (spread ~ 6 m), f_res in seconds (spread ~ 0.05 s). Only ids 1 and
// 2 are near-optimal.
Population Pop() {
  Population p;
  const double v[4][2] = {{-6.0, 0.20}, {0.0, 0.25}, {3.0, 0.30}, {6.0, 0.35}};
  for (int i = 0; i < 4; ++i) {
    opt::GenomeRecord r;
    r.index = i;
    r.theta = {0.6 + 0.1 * i, 1, 1, 1, 1, 1, 1, 1};
    r.v = {v[i][0], v[i][1]};
    p.archive.Add(r);
  }
  p.near_optimal = {1, 2};
  return p;
}

TEST(ObjectiveSpaceTest, ScaleIsTheSampleStandardDeviationOfEachAxis) {
  // x = (1, 2, 3, 4): mean 2.5, Σd² = 5, s = √(5/3); y = (10, 10, 10, 14): mean 11, Σd² = 12, s = 2.
  const std::vector<opt::Point2> pts = {{1, 10}, {2, 10}, {3, 10}, {4, 14}};
  const ObjectiveScale s = SpreadScale(pts);
  EXPECT_DOUBLE_EQ(s.agg, std::sqrt(5.0 / 3.0));
  EXPECT_DOUBLE_EQ(s.res, 2.0);
  const std::vector<opt::Point2> flat = {{1, 2}, {3, 2}};
  EXPECT_THROW(SpreadScale(flat), Error);  // f_res has no spread
  EXPECT_THROW(SpreadScale(std::vector<opt::Point2>{{1, 2}}), Error);
}

TEST(ObjectiveSpaceTest, AnActionMovesVByExactlyEpsilonInNormalizedUnits) {
  const Population p = Pop();
  SpaceSpec spec;
  spec.scale = {4.0, 0.05};  // powers of two and a decimal: exact division where it can be
  const ObjectiveSpace space(&p, spec);
  const game::ObjectivePoint v = space.V(1);
  EXPECT_EQ(v.v[0], 0.0);
  EXPECT_EQ(v.v[1], 0.25 / 0.05);
  game::ObjectiveGameConfig g;
  g.step = 1.0;
  for (int a = 0; a < g.num_actions(); ++a) {
    const game::ObjectivePoint w = game::ApplyAction(v, a, g);
    const int axis = a / 2;
    EXPECT_EQ(w.v[axis] - v.v[axis], a % 2 == 0 ? 1.0 : -1.0) << a;
    EXPECT_EQ(w.v[1 - axis], v.v[1 - axis]) << a;
  }
  // One step of f_res in raw units is one scale: 0.05 s, not the 1 s it was in raw V.
  const game::ObjectivePoint up = game::ApplyAction(v, 2, g);
  EXPECT_NEAR(up.v[1] * spec.scale.res - 0.25, 0.05, 1e-15);
}

TEST(ObjectiveSpaceTest, InverseMapReturnsTheNearestPointOfTheNearOptimalSet) {
  const Population p = Pop();
  SpaceSpec spec;
  spec.scale = {3.0, 0.05};
  const ObjectiveSpace over_no(&p, spec);
  EXPECT_EQ(over_no.inverse_ids(), (std::vector<int>{1, 2}));
  // Right on point 3 (6 m, 0.35 s): P_all's nearest is 3 itself, P_no's is 2.
  const game::ObjectivePoint at3 = over_no.Normalize(6.0, 0.35);
  EXPECT_EQ(over_no.Nearest(at3), 2);
  EXPECT_EQ(over_no.InverseMap(at3).gamma(), p.archive[2].theta[0]);
  spec.inverse_over = InverseOver::kAll;
  const ObjectiveSpace over_all(&p, spec);
  EXPECT_EQ(over_all.Nearest(at3), 3);
  // Normalized distances, not raw ones: (1 m, 0.30 s) is nearer to point 1 (0 m, 0.25 s) in raw
  // V (1.001 against 2.0), but in units of the scales it is (0.33, 6) against (0, 5) and (1, 6):
  // nearer to point 2.
  EXPECT_EQ(over_no.Nearest(over_no.Normalize(1.0, 0.30)), 2);
  SpaceSpec raw_spec;
  raw_spec.units = Units::kRaw;
  EXPECT_EQ((ObjectiveSpace{&p, raw_spec}.Nearest(over_no.Normalize(1.0, 0.30))), 1);
  // The located opponent is the inverse set's nearest point's V.
  EXPECT_EQ(over_no.Locate(6.0, 0.35), over_no.V(2));
}

TEST(ObjectiveSpaceTest, TiesGoToTheLowerId) {
  Population p;
  for (int i = 0; i < 2; ++i) {  // exact in binary: (0 m, 0.25 s) and (4 m, 0.3125 s)
    opt::GenomeRecord r;
    r.index = i;
    r.theta = {0.6, 1, 1, 1, 1, 1, 1, 1};
    r.v = {4.0 * i, 0.25 + 0.0625 * i};
    p.archive.Add(r);
    p.near_optimal.push_back(i);
  }
  SpaceSpec spec;
  spec.scale = {4.0, 0.0625};
  const ObjectiveSpace s(&p, spec);
  EXPECT_EQ(s.Nearest(s.Normalize(2.0, 0.28125)), 0);  // the exact midpoint (0.5, 4.5)
  EXPECT_EQ(s.Nearest(s.Normalize(2.0 + 1e-9, 0.28125)), 1);
}

TEST(ObjectiveSpaceTest, RawUnitsLeaveVAsMeasured) {
  const Population p = Pop();
  SpaceSpec spec;
  spec.units = Units::kRaw;
  const ObjectiveSpace raw(&p, spec);
  for (int id = 0; id < 4; ++id) {
    EXPECT_EQ(raw.V(id).v[0], p.archive[id].v[0]);
    EXPECT_EQ(raw.V(id).v[1], p.archive[id].v[1]);
  }
}

TEST(ObjectiveSpaceTest, TheSpecFileRoundTripsExactlyAndIsChecked) {
  const auto dir = testing::MakeTempDir("space");
  SpaceSpec spec;
  spec.scale = {std::sqrt(2.0) * 3.1, 1.0 / 3.0};
  WriteSpaceSpec(dir / "objective_space.json", spec);
  EXPECT_EQ(ReadSpaceSpec(dir / "objective_space.json"), spec);
  io::WriteFileAtomic(dir / "bad.json", "{\"units\": \"metres\", \"inverse_over\": \"p_no\", \"scale\": {}}");
  try {
    ReadSpaceSpec(dir / "bad.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
  }
  Population empty = Pop();
  empty.near_optimal.clear();
  EXPECT_THROW((ObjectiveSpace{&empty, SpaceSpec{}}), Error);
}

}  // namespace
}  // namespace gtos::objective
