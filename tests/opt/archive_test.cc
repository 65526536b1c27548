#include "common/opt/archive.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "common/core/error.h"

namespace gtos::opt {
namespace {

GenomeRecord Record(int generation, int index, Point2 v) {
  GenomeRecord r;
  r.generation = generation;
  r.index = index;
  r.theta = {0.8, 1.0 + index, 2, 3, 4, 5, 6, 7};
  r.v = v;
  return r;
}

// A population with a known front: 30 points on the arc |V| = 3 (f_agg, f_res ≥ 0, both
// maximized: the arc is the front), 30 on |V| = 2.8 at the same angles (0.2 from an arc point:
// near-optimal), 30 on |V| = 2.0 (1.0 away: not near).
Archive RingPopulation() {
  Archive a;
  int idx = 0;
  for (double r : {3.0, 2.8, 2.0})
    for (int i = 0; i < 30; ++i) {
      const double t = (std::numbers::pi / 2) * i / 29.0;
      a.Add(Record(static_cast<int>(r * 10), idx++, {r * std::cos(t), r * std::sin(t)}));
    }
  return a;
}

TEST(ArchiveTest, SetsOnAKnownFront) {
  const Archive a = RingPopulation();
  SetsOptions o;
  o.dpp.k = 10;
  o.seed = 42;
  const PopulationSets s = ComputeSets(a, o);
  std::vector<int> arc(30), arc_and_near(60);
  for (int i = 0; i < 30; ++i) arc[static_cast<std::size_t>(i)] = i;
  for (int i = 0; i < 60; ++i) arc_and_near[static_cast<std::size_t>(i)] = i;
  EXPECT_EQ(s.pareto, arc);
  EXPECT_EQ(s.near_optimal, arc_and_near);
  ASSERT_EQ(s.dpp.size(), 2u);
  std::set<int> seen;
  for (const auto& d : s.dpp) {
    EXPECT_EQ(d.size(), 10u);
    for (int id : d) {
      EXPECT_LT(id, 60);  // ⊆ P_no
      EXPECT_TRUE(seen.insert(id).second);  // disjoint
    }
  }
  EXPECT_EQ(ComputeSets(a, o).dpp, s.dpp);  // same seed, same subsets
  o.dpp.k = 31;
  EXPECT_THROW(ComputeSets(a, o), Error);  // 62 > 60 near-optimal points
}

TEST(ArchiveTest, MinMaxScalingChangesTheMetric) {
  // f_agg spans 100 m, f_res 1 s. (75, 0) is dominated by (100, 0): 25 m away raw, 0.25 scaled
  // by the ranges. (50, 0.5) is 0.2 below the front point (50, 0.7) in both metrics.
  Archive a;
  a.Add(Record(0, 0, {0.0, 1.0}));    // front
  a.Add(Record(0, 1, {100.0, 0.0}));  // front
  a.Add(Record(0, 2, {50.0, 0.7}));   // front
  a.Add(Record(0, 3, {50.0, 0.5}));
  a.Add(Record(0, 4, {75.0, 0.0}));
  SetsOptions o;
  o.dpp.k = 1;
  o.dpp.count = 1;
  o.dpp.sigma = 1.0;
  EXPECT_EQ(ComputeSets(a, o).near_optimal, (std::vector<int>{0, 1, 2, 3}));
  o.scaling = VScaling::kMinMax;
  EXPECT_EQ(ComputeSets(a, o).near_optimal, (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(ArchiveTest, InverseMapIsNearestNeighbourWithLowestIdOnTies) {
  Archive a;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) a.Add(Record(i, j, {static_cast<double>(i), static_cast<double>(j)}));
  EXPECT_EQ(a.Nearest({2.1, 2.9}), 2 * 5 + 3);
  EXPECT_EQ(a.Nearest({-5.0, -5.0}), 0);
  EXPECT_EQ(a.Nearest({0.5, 0.0}), 0);   // tie between (0,0) and (1,0): the lower id
  const std::vector<int> candidates{24, 20};
  EXPECT_EQ(a.Nearest({0.0, 0.0}, candidates), 20);  // (4, 0) is nearer than (4, 4)
  EXPECT_EQ(a[a.Nearest({4.2, 0.1})].theta[1], 1.0);  // F⁻¹ returns a θ: the record's
}

TEST(ArchiveTest, BadRecordsAreErrors) {
  Archive a;
  EXPECT_THROW(a.Nearest({0, 0}), Error);
  a.Add(Record(0, 0, {0, 0}));
  EXPECT_THROW(a.Add(Record(0, 0, {1, 1})), Error);  // duplicate (generation, index)
  GenomeRecord r = Record(0, 1, {1, 1});
  r.theta.pop_back();
  EXPECT_THROW(a.Add(r), Error);
  r = Record(0, 2, {std::nan(""), 1});
  EXPECT_THROW(a.Add(r), Error);
  r = Record(0, 3, {1, 1});
  r.crash_rate = 1.5;
  EXPECT_THROW(a.Add(r), Error);
  EXPECT_EQ(a.size(), 1);
  const std::vector<int> bad{7};
  EXPECT_THROW(a.Nearest({0, 0}, bad), Error);
}

}  // namespace
}  // namespace gtos::opt
