#include "common/opt/archive.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "common/core/error.h"
#include "common/opt/bounds.h"
#include "common/opt/mo_cmaes.h"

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

// The issue-5 pipeline on a synthetic Objective Space: MO-CMA-ES over the planner's θ box
// (μ = 100) maximizing V = (f_agg, f_res) of a DTLZ2-like map (front: the quarter circle of
// radius 4), every genome archived, then the sets. Checked against definitions: P_pf is exactly
// the non-dominated set of −V (brute force), every P_no point lies within d_near of a P_pf point
// and every other point farther, the DPP subsets are disjoint N = 20 subsets of P_no.
TEST(ArchiveTest, PopulationSynthesisPipelineOnASyntheticObjectiveSpace) {
  const BoxTransform box = PlannerThetaBox();
  MoCmaesOptions o;
  o.lower = box.lower();
  o.upper = box.upper();
  o.mu = 100;
  o.seed = 5;
  o.reference_point = {0.0, 0.0};  // objectives −V ≤ 0 on the interesting part
  auto v_of = [&](const Eigen::VectorXd& theta) {
    const Eigen::VectorXd u = box.ToNormalized(theta);
    double g = 0;
    for (Eigen::Index i = 1; i < u.size(); ++i) g += (u[i] - 0.5) * (u[i] - 0.5);
    const double a = u[0] * std::numbers::pi / 2;
    return Point2{4.0 * std::cos(a) / (1 + g), 4.0 * std::sin(a) / (1 + g)};
  };
  MoCmaes es(o);
  Archive archive;
  for (int gen = 0; gen < 30; ++gen) {
    for (int i = 0; i < es.batch_size(); ++i) {
      GenomeRecord r;
      r.generation = gen;
      r.index = i;
      const Eigen::VectorXd theta = es.Candidate(i);
      r.theta.assign(theta.data(), theta.data() + theta.size());
      r.v = v_of(theta);
      archive.Add(r);
      es.Tell(gen, i, {-r.v[0], -r.v[1]});
    }
  }
  ASSERT_EQ(archive.size(), 3000);
  EXPECT_GT(es.history().back().archive_hypervolume, es.history().front().archive_hypervolume);
  SetsOptions so;
  so.seed = 11;
  const PopulationSets sets = ComputeSets(archive, so);
  const Eigen::MatrixXd v = archive.ObjectiveSpace();
  std::printf("P_all %d, P_pf %zu, P_no %zu, archive HV %.4f (true front 4pi = %.4f)\n",
              archive.size(), sets.pareto.size(), sets.near_optimal.size(),
              es.history().back().archive_hypervolume, 4.0 * std::numbers::pi);
  std::vector<int> brute_front;
  for (int i = 0; i < archive.size(); ++i) {
    bool dominated = false;
    for (int j = 0; j < archive.size() && !dominated; ++j)
      dominated = v(j, 0) >= v(i, 0) && v(j, 1) >= v(i, 1) && (v(j, 0) > v(i, 0) || v(j, 1) > v(i, 1));
    if (!dominated) brute_front.push_back(i);
  }
  EXPECT_EQ(sets.pareto, brute_front);
  std::set<int> near(sets.near_optimal.begin(), sets.near_optimal.end());
  for (int i = 0; i < archive.size(); ++i) {
    double d = 1e300;
    for (int q : sets.pareto) d = std::min(d, (v.row(i) - v.row(q)).norm());
    EXPECT_EQ(near.count(i) == 1, d <= so.d_near) << "point " << i;
  }
  ASSERT_EQ(sets.dpp.size(), 2u);
  std::set<int> seen;
  for (const auto& subset : sets.dpp) {
    EXPECT_EQ(subset.size(), 20u);
    for (int id : subset) {
      EXPECT_EQ(near.count(id), 1u);
      EXPECT_TRUE(seen.insert(id).second);
    }
  }
  // F⁻¹ of a front point's V returns that point's θ.
  const int p = sets.pareto[sets.pareto.size() / 2];
  EXPECT_EQ(archive.Nearest(archive[p].v), p);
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
