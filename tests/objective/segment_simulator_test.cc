// The game enumerator on the real racing simulator: F⁻¹ picks the nearest population point, and
// prefix-shared enumeration (snapshot and branch) equals full replay of every game bitwise.
#include <gtest/gtest.h>

#include "common/planner/race_setup.h"
#include "common/objective/segment_simulator.h"
#include "tests/support/test_paths.h"

namespace gtos::objective {
namespace {

Population Pop() {
  Population p;
  opt::Archive& a = p.archive;
  // Five planners spread over V; θ differ so that F⁻¹ visibly switches policies.
  const double vs[5][2] = {{-4.0, 0.30}, {-1.0, 0.25}, {0.0, 0.22}, {1.0, 0.21}, {4.0, 0.18}};
  const double gammas[5] = {0.6, 0.7, 0.8, 0.9, 1.0};
  for (int i = 0; i < 5; ++i) {
    opt::GenomeRecord r;
    r.generation = 0;
    r.index = i;
    r.theta = {gammas[i], 5, 5, 5, 5, 10.0 - 2 * i, 2.0 + 2 * i, 3};
    r.v = {vs[i][0], vs[i][1]};
    a.Add(r);
    p.near_optimal.push_back(i);
  }
  return p;
}

// Raw units, F⁻¹ over all five points.
SpaceSpec Raw() {
  SpaceSpec s;
  s.units = Units::kRaw;
  s.inverse_over = InverseOver::kAll;
  return s;
}

struct RaceFixture {
  TrackModel track = TrackModel::Load(testing::TrackDir("Spielberg"));
  VehicleParams vp;
  RaceLine line = PlannerLine(track, vp);
  Race race{track, line, SharedSpiralLut(testing::TestLutPath()), vp};
  Population population = Pop();
  ObjectiveSpace space{&population, Raw()};
  RaceSnapshot start = [&] {
    const CarStart s[2] = {Race::OnLine(line, 30.0, 0.0, 3.0), Race::OnLine(line, 34.0, 0.0, 3.0)};
    return race.Start(s, 7);
  }();
};

TEST(RaceSegmentTest, InverseMapPicksTheNearestPopulationPoint) {
  RaceFixture s;
  RaceSegmentSimulator sim(&s.race, &s.space, RolloutConfig{});
  game::ObjectivePoint v;
  v.v = {0.9, 0.2, 0, 0};
  EXPECT_EQ(sim.InverseMap(v).gamma(), 0.9);
  v.v = {-3.0, 0.3, 0, 0};
  EXPECT_EQ(sim.InverseMap(v).gamma(), 0.6);
  v.v = {10.0, 0.0, 0, 0};
  EXPECT_EQ(sim.InverseMap(v).gamma(), 1.0);
}

TEST(RaceSegmentTest, PrefixSharedEnumerationEqualsNaiveReplayOnTheRealSimulator) {
  RaceFixture s;
  RolloutConfig rc;
  rc.lidar_hz = 10.0;
  RaceSegmentSimulator sim(&s.race, &s.space, rc);
  game::ObjectiveGameConfig g;
  g.num_segments = 2;  // one decision point: 1 + 16 segments shared, 2 x 16 replayed
  g.num_objectives = 2;
  g.step = 1.0;
  g.horizon_s = 3.0;
  game::ObjectivePoint ego, opp;
  ego.v = {0.0, 0.22, 0, 0};
  opp.v = {-1.0, 0.25, 0, 0};
  const game::EnumeratedTree shared = game::EnumerateTree(sim, s.start, ego, opp, g);
  const game::EnumeratedTree naive = game::EnumerateTreeNaive(sim, s.start, ego, opp, g);
  EXPECT_TRUE(shared.SameRecords(naive));
  EXPECT_LE(shared.segments_simulated, 17);
  EXPECT_GT(naive.segments_simulated, shared.segments_simulated);
  // The actions change the race: not every leaf ends with the same progress difference.
  double lo = 1e9, hi = -1e9;
  for (std::int64_t i = g.LevelOffset(1); i < g.num_segment_nodes(); ++i) {
    if (shared.status[static_cast<std::size_t>(i)] == game::SegmentStatus::kNotPlayed) continue;
    const double d = shared.progress_ego[static_cast<std::size_t>(i)] - shared.progress_opp[static_cast<std::size_t>(i)];
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  EXPECT_GT(hi - lo, 0.1);
  // Tasks of one first joint action each, merged in any order, equal the monolithic tree.
  std::vector<game::SubtreeResult> parts;
  for (int j = g.num_joint_actions() - 1; j >= 0; --j) {
    parts.push_back(game::EnumerateSubtree(sim, s.start, ego, opp, g, j));
  }
  const game::EnumeratedTree merged = game::MergeSubtrees(g, ego, opp, parts);
  EXPECT_TRUE(merged.SameRecords(shared));
}

}  // namespace
}  // namespace gtos::objective
