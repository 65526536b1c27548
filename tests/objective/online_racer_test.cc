// The online racer on the real simulator: a race of d decisions is the prefix of a race of more
// decisions (so one race reports both the tree's m − 1 and the paper's m decisions), the non-GT
// ego keeps its planner, the GT ego moves by exactly its actions and drives F⁻¹ of its V, a
// racer opponent decides from its own side, and the opponent's previous move is inferred from
// its located V's as the game's action.
#include "common/objective/online_racer.h"

#include <gtest/gtest.h>

#include "common/core/error.h"
#include "common/core/random.h"
#include "common/planner/race_setup.h"
#include "common/sim/collision.h"
#include "tests/support/test_paths.h"

namespace gtos::objective {
namespace {

Population Pop() {
  Population p;
  const double vs[5][2] = {{-4.0, 0.30}, {-1.0, 0.25}, {0.0, 0.22}, {1.0, 0.21}, {4.0, 0.18}};
  const double gammas[5] = {0.6, 0.7, 0.8, 0.9, 1.0};
  for (int i = 0; i < 5; ++i) {
    opt::GenomeRecord r;
    r.index = i;
    r.theta = {gammas[i], 5, 5, 5, 5, 10.0 - 2 * i, 2.0 + 2 * i, 3};
    r.v = {vs[i][0], vs[i][1]};
    p.archive.Add(r);
    p.near_optimal.push_back(i);
  }
  return p;
}

// A network of random weights with the layout's width: its argmax moves the ego around.
nn::MlpModel RandomModel(int inputs, std::uint64_t seed) {
  nn::MlpModel m;
  m.spec.sizes = {inputs, 16, 1};
  m.spec.activation = nn::Activation::kTanh;
  m.standardizer = nn::Standardizer::Identity(inputs);
  const nn::ParamLayout layout(m.spec);
  m.params = Eigen::VectorXf::Zero(layout.size());
  Rng rng(seed);
  nn::InitPytorchDefault<float>(m.spec, layout, &rng, std::span<float>(m.params.data(), m.params.size()));
  m.feature_layout_hash = std::string(64, '0');
  m.train_config_hash = std::string(64, '0');
  return m;
}

struct Fixture {
  TrackModel track = TrackModel::Load(testing::TrackDir("Spielberg"));
  VehicleParams vp;
  RaceLine line = PlannerLine(track, vp);
  Race race{track, line, SharedSpiralLut(testing::TestLutPath()), vp};
  Population pop = Pop();
  ObjectiveSpace space{&pop, [] {
                         SpaceSpec s;
                         s.scale = {2.0, 0.04};
                         return s;
                       }()};
  OnlineRaceConfig Config(int decisions) const {
    OnlineRaceConfig c;
    c.game.num_segments = 3;
    c.game.horizon_s = 4.5;  // 1.5-s segments
    c.features = game::FeatureKind::kPaper;
    c.decisions = decisions;
    c.population_segment_s = 8.0;
    c.rollout.lidar_hz = 10.0;
    return c;
  }
  RaceSnapshot Start(double from = 30.0) {
    // Side by side, 0.35 m left and right of the line, on the first line from s = 30 m on where
    // both footprints (grown by 0.1 m, as the race stage's starts) are clear of the walls.
    for (double at = from; at < line.line.length(); at += 2.0) {
      const CarStart s[2] = {Race::OnLine(line, at, 0.35, 3.0), Race::OnLine(line, at, -0.35, 3.0)};
      bool clear = true;
      for (const CarStart& c : s) {
        OrientedBox box;
        box.x = c.x;
        box.y = c.y;
        box.yaw = c.yaw;
        box.length = vp.length + 0.2;
        box.width = vp.width + 0.2;
        clear = clear && !BoxHitsMap(track.map(), box);
      }
      if (clear) return race.Start(s, 11);
    }
    ADD_FAILURE() << "no clear side-by-side start on Spielberg";
    const CarStart s[2] = {Race::OnLine(line, 30.0, 0.35, 3.0), Race::OnLine(line, 30.0, -0.35, 3.0)};
    return race.Start(s, 11);
    return race.Start(s, 11);
  }
};

TEST(OnlineRacerTest, InferredActionIsTheLargerMoveInUnitsOfTheGame) {
  game::ObjectiveGameConfig g;
  game::ObjectivePoint a, b;
  a.v = {0.0, 0.0, 0, 0};
  b.v = {0.4, -1.2, 0, 0};
  EXPECT_EQ(InferredAction(a, b, g), 3);  // f_res − ε
  b.v = {2.0, 1.0, 0, 0};
  EXPECT_EQ(InferredAction(a, b, g), 0);  // f_agg + ε
  b.v = {-2.0, 1.0, 0, 0};
  EXPECT_EQ(InferredAction(a, b, g), 1);
  EXPECT_EQ(InferredAction(a, a, g), -1);  // no move: no action one-hot
}

TEST(OnlineRacerTest, ShorterRacesArePrefixesAndGtMovesByItsActions) {
  Fixture f;
  const game::FeatureLayout layout(f.Config(2).game, game::FeatureKind::kPaper);
  nn::Predictor predictor(RandomModel(layout.size(), 3), 4);
  const game::ObjectivePoint v0 = f.space.V(2);
  OpponentSpec opp;
  opp.theta = ThetaOf(f.pop.archive[4]);
  OnlineRacer long_race(&f.race, GtPolicy{&f.space, &predictor}, f.Config(3));
  OnlineRacer short_race(&f.race, GtPolicy{&f.space, &predictor}, f.Config(2));
  // The first start line (from 30 m on, every 50 m) from which the short race ends without a
  // collision (a collision ends a race early, and the prefix is then shorter than three segments).
  RaceSnapshot start;
  OnlineRaceResult b;
  for (double from = 30.0; from < 400.0; from += 50.0) {
    start = f.Start(from);
    b = short_race.Run(start, v0, opp);
    if (!b.collision) break;
  }
  ASSERT_FALSE(b.collision) << "every start line ends in a collision";
  const OnlineRaceResult a = long_race.Run(start, v0, opp);
  EXPECT_EQ(b.segments_played, 3);
  ASSERT_GE(a.segments_played, 3);
  // The 2-decision race is the first three segments of the 3-decision race, bit for bit.
  EXPECT_EQ(a.GapAfter(2), b.gap_m);
  for (int s = 0; s < 3; ++s) EXPECT_EQ(a.segment_gap[static_cast<std::size_t>(s)], b.segment_gap[static_cast<std::size_t>(s)]);
  EXPECT_EQ(std::vector<int>(a.ego.actions.begin(), a.ego.actions.begin() + 2), b.ego.actions);
  if (!a.collision) EXPECT_EQ(a.segments_played, 4);
  // The GT ego's V moves by exactly its actions; each segment drives F⁻¹ of its V.
  game::ObjectiveGameConfig g = f.Config(3).game;
  for (std::size_t k = 0; k < a.ego.actions.size(); ++k) {
    EXPECT_EQ(a.ego.v[k + 1], game::ApplyAction(a.ego.v[k], a.ego.actions[k], g));
  }
  for (std::size_t k = 0; k < a.ego.v.size(); ++k) EXPECT_EQ(a.ego.inverse_ids[k], f.space.Nearest(a.ego.v[k]));
  ASSERT_EQ(a.ego.predicted.size(), a.ego.actions.size());
  EXPECT_EQ(a.ego.predicted.front().size(), 4u);
  // Located opponents are points of the inverse set.
  for (const auto& v : a.ego.opp_located) EXPECT_EQ(v, f.space.V(f.space.Nearest(v)));
  // The same race again: bitwise the same (a pure function of start, policies, model).
  const OnlineRaceResult again = long_race.Run(start, v0, opp);
  EXPECT_EQ(again.segment_gap, a.segment_gap);
  EXPECT_EQ(again.ego.actions, a.ego.actions);
}

TEST(OnlineRacerTest, AControlEgoTakesItsFixedActionAtEveryDecision) {
  Fixture f;
  OpponentSpec opp;
  opp.theta = ThetaOf(f.pop.archive[4]);
  for (int action = 0; action < 4; ++action) {
    OnlineRacer control(&f.race, GtPolicy{&f.space, nullptr, action}, f.Config(2));
    const OnlineRaceResult r = control.Run(f.Start(), f.space.V(2), opp);
    ASSERT_EQ(r.ego.actions.size() + 1, static_cast<std::size_t>(r.segments_played));
    const game::ObjectiveGameConfig g = f.Config(2).game;
    for (std::size_t k = 0; k < r.ego.actions.size(); ++k) {
      EXPECT_EQ(r.ego.actions[k], action);
      EXPECT_EQ(r.ego.v[k + 1], game::ApplyAction(r.ego.v[k], action, g));
      EXPECT_EQ(r.ego.inverse_ids[k + 1], f.space.Nearest(r.ego.v[k + 1]));
    }
  }
  EXPECT_THROW(OnlineRacer(&f.race, GtPolicy{&f.space, nullptr, 4}, f.Config(2)), Error);
}

TEST(OnlineRacerTest, NonGtKeepsItsPlannerAndARacerOpponentDecidesFromItsSide) {
  Fixture f;
  const game::FeatureLayout layout(f.Config(2).game, game::FeatureKind::kPaper);
  nn::Predictor predictor(RandomModel(layout.size(), 5), 4);
  OnlineRacer non_gt(&f.race, GtPolicy{&f.space, nullptr}, f.Config(2));
  OpponentSpec opp;
  opp.racer = GtPolicy{&f.space, &predictor};
  opp.racer_v0 = f.space.V(1);
  const OnlineRaceResult r = non_gt.Run(f.Start(), f.space.V(3), opp);
  EXPECT_TRUE(r.ego.actions.empty());
  for (int id : r.ego.inverse_ids) EXPECT_EQ(id, 3);
  ASSERT_FALSE(r.opp.v.empty());
  EXPECT_EQ(r.opp.v.front(), f.space.V(1));
  EXPECT_EQ(r.opp.actions.size() + 1, static_cast<std::size_t>(r.segments_played));
  for (std::size_t k = 0; k < r.opp.actions.size(); ++k) {
    EXPECT_EQ(r.opp.v[k + 1], game::ApplyAction(r.opp.v[k], r.opp.actions[k], f.Config(2).game));
  }
  // More decisions than the features hold are refused.
  EXPECT_THROW(OnlineRacer(&f.race, GtPolicy{&f.space, nullptr}, f.Config(4)), Error);
}

}  // namespace
}  // namespace gtos::objective
