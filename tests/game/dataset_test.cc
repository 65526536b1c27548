#include "common/game/dataset.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "common/core/csv.h"
#include "common/game/features.h"
#include "common/game/synthetic_simulator.h"
#include "common/io/npy.h"
#include "common/io/sha256.h"

namespace gtos::game {
namespace {

namespace fs = std::filesystem;

EnumeratedTree Tree(int m, int k, const ObjectivePoint& e0, const ObjectivePoint& o0) {
  ObjectiveGameConfig c;
  c.num_segments = m;
  c.num_objectives = k;
  c.horizon_s = 8.0 * m;
  SyntheticSegmentSimulator sim(SyntheticSimulatorParams{});
  return EnumerateTree(sim, sim.Start(), e0, o0, c);
}

ObjectiveGame Game(int m, int k, const ObjectivePoint& e0, const ObjectivePoint& o0) {
  return BuildObjectiveGame(Tree(m, k, e0, o0));
}

TEST(FeaturesTest, LayoutIsFortyForMFourKTwo) {
  const FeatureLayout l{ObjectiveGameConfig{}, FeatureKind::kRaceGap};
  EXPECT_EQ(l.size(), 40);
  EXPECT_EQ(l.opp_values(), 8);
  EXPECT_EQ(l.masks(), 16);
  EXPECT_EQ(l.action_one_hot(), 32);
  EXPECT_EQ(l.gap_history(), 36);
  const auto names = l.Names();
  ASSERT_EQ(names.size(), 40u);
  EXPECT_EQ(names[0], "self_v[0][0]");
  EXPECT_EQ(names[3], "self_v[1][1]");
  EXPECT_EQ(names[8], "opp_v[0][0]");
  EXPECT_EQ(names[16], "mask_self_v[0][0]");
  EXPECT_EQ(names[32], "action[0]");
  EXPECT_EQ(names[36], "gap[0]");
  EXPECT_EQ(names[39], "gap[3]");
  // 4mk + 2k + m in general (m = 3, k = 2: 31).
  ObjectiveGameConfig c;
  c.num_segments = 3;
  EXPECT_EQ((FeatureLayout{c, FeatureKind::kRaceGap}.size()), 31);
  // The paper's layout: the same V histories and masks, the candidate action, then the
  // opponent's previous action one-hot: 4mk + 4k (40 at m = 4, k = 2; 32 at m = 3).
  const FeatureLayout p{ObjectiveGameConfig{}, FeatureKind::kPaper};
  EXPECT_EQ(p.size(), 40);
  EXPECT_EQ(p.opp_action_one_hot(), 36);
  EXPECT_EQ(p.gap_history(), -1);
  EXPECT_EQ(l.opp_action_one_hot(), -1);
  const auto pn = p.Names();
  ASSERT_EQ(pn.size(), 40u);
  EXPECT_EQ(pn[35], "action[3]");
  EXPECT_EQ(pn[36], "opp_action[0]");
  EXPECT_EQ(pn[39], "opp_action[3]");
  EXPECT_EQ((FeatureLayout{c, FeatureKind::kPaper}.size()), 32);
}

TEST(FeaturesTest, SegmentGapsAreTheTreesProgressDifferences) {
  ObjectivePoint e0, o0;
  e0.v = {1.0, 2.0, 0, 0};
  o0.v = {-1.0, 3.0, 0, 0};
  const EnumeratedTree t = Tree(3, 2, e0, o0);
  const ObjectiveGame g = BuildObjectiveGame(t);
  ASSERT_EQ(g.segment_gap.size(), t.status.size());
  int nonzero = 0;
  for (std::size_t i = 0; i < t.status.size(); ++i) {
    const double want = t.status[i] == SegmentStatus::kNotPlayed ? 0.0 : t.progress_ego[i] - t.progress_opp[i];
    EXPECT_EQ(g.segment_gap[i], want) << i;
    nonzero += want != 0.0;
  }
  EXPECT_GT(nonzero, 0);  // the synthetic race separates the cars
}

TEST(FeaturesTest, ValuesMasksOneHotAndGapsByHand) {
  ObjectivePoint e0, o0;
  e0.v = {1.0, 2.0, 0, 0};
  o0.v = {-1.0, 3.0, 0, 0};
  const ObjectiveGame g = Game(4, 2, e0, o0);
  // Player 1's infoset at level 2 after joints j1 = 3·4+1 = 13 (ego f_res−ε, opp f_agg−ε) and
  // j2 = 0·4+2 = 2 (ego f_agg+ε, opp f_res+ε): code 13·16 + 2 = 210. Its path: segment nodes
  // 0 (level 0), 1 + 13 = 14 (level 1), 1 + 16 + 210 = 227 (level 2).
  const int inf = g.game.FindInfoset("p1/2/210");
  ASSERT_GE(inf, 0);
  std::vector<float> f(40);
  const FeatureLayout race_gap(g.config, FeatureKind::kRaceGap), paper(g.config, FeatureKind::kPaper);
  WriteFeatures(g, race_gap, inf, 3, f);
  // Gaps from the acting player's side: player 1 sees s_opp − s_ego.
  const auto gap = [&](int node) { return static_cast<float>(-g.segment_gap[static_cast<std::size_t>(node)]); };
  // self = the opponent: (−1, 3) → (−2, 3) → (−2, 4); other = the ego: (1, 2) → (1, 1) → (2, 1).
  const std::vector<float> want = {
      -1, 3, -2, 3, -2, 4, 0, 0,  // self (the opponent) slots 0..2, slot 3 padding
      1, 2, 1, 1, 2, 1, 0, 0,     // other (the ego)
      1, 1, 1, 1, 1, 1, 0, 0,     // masks of self
      1, 1, 1, 1, 1, 1, 0, 0,     // masks of other
      0, 0, 0, 1,                 // candidate action 3
      gap(0), gap(14), gap(227), 0,  // gaps at the end of segments 0..2, slot 3 padding
  };
  EXPECT_EQ(f, want);
  EXPECT_NE(gap(14), gap(227));
  // The paper's layout: the same first 36, then the opponent's (here: the ego's) action at the
  // last decision, j2 = 0·4+2: the ego played 0 (f_agg+ε).
  WriteFeatures(g, paper, inf, 3, f);
  std::vector<float> want_paper(want.begin(), want.begin() + 36);
  want_paper.insert(want_paper.end(), {1, 0, 0, 0});
  EXPECT_EQ(f, want_paper);
  // Player 0's infoset at the same place sees the opponent's action 2 (f_res+ε).
  WriteFeatures(g, paper, g.game.FindInfoset("p0/2/210"), 1, f);
  EXPECT_EQ(std::vector<float>(f.begin() + 36, f.end()), (std::vector<float>{0, 0, 1, 0}));
  // The ego's root infoset: only slot 0, the gap after segment 0 from the ego's side.
  WriteFeatures(g, race_gap, g.game.FindInfoset("p0/0/0"), 0, f);
  const std::vector<float> root = {1, 2, 0, 0, 0, 0, 0, 0, -1, 3, 0, 0, 0, 0, 0, 0, 1, 1, 0, 0,
                                   0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0,
                                   static_cast<float>(g.segment_gap[0]), 0, 0, 0};
  EXPECT_EQ(f, root);
  WriteFeatures(g, paper, g.game.FindInfoset("p0/0/0"), 0, f);
  EXPECT_EQ(std::vector<float>(f.begin() + 36, f.end()), (std::vector<float>{0, 0, 0, 0}));  // no action yet
}

// The online racer writes its rows from explicit histories (WriteFeatureRow); for the same
// history they must be the offline dataset's rows, for both players and every level.
TEST(FeaturesTest, OnlineRowsFromHistoriesEqualTheOfflineRows) {
  ObjectivePoint e0, o0;
  e0.v = {0.5, 1.5, 0, 0};
  o0.v = {-0.5, 2.5, 0, 0};
  const ObjectiveGame g = Game(4, 2, e0, o0);
  int checked = 0;
  for (const FeatureKind kind : {FeatureKind::kPaper, FeatureKind::kRaceGap}) {
    const FeatureLayout layout(g.config, kind);
    std::vector<float> offline(static_cast<std::size_t>(layout.size())), online(offline.size());
    for (int inf = 0; inf < g.game.num_infosets(); ++inf) {
      const int level = g.infoset_level[static_cast<std::size_t>(inf)];
      const std::int64_t code = g.infoset_code[static_cast<std::size_t>(inf)];
      const int player = g.game.infoset_player(inf);
      std::vector<ObjectivePoint> ego(8), opp(8);
      VHistory(g.config, e0, o0, level, code, ego, opp);
      std::vector<int> joint(static_cast<std::size_t>(std::max(level, 1)));
      DecodeJointActions(g.config, level, code, joint);
      std::vector<double> gap;
      std::int64_t c = 0;
      for (int s = 0; s <= level; ++s) {  // the path's segment nodes, from the root
        if (s > 0) c = c * g.config.num_joint_actions() + joint[static_cast<std::size_t>(s - 1)];
        const double d = g.segment_gap[static_cast<std::size_t>(g.config.LevelOffset(s) + c)];
        gap.push_back(player == 0 ? d : -d);
      }
      const auto& self = player == 0 ? ego : opp;
      const auto& other = player == 0 ? opp : ego;
      FeatureHistory h;
      h.self_v = std::span<const ObjectivePoint>(self).first(static_cast<std::size_t>(level + 1));
      h.opp_v = std::span<const ObjectivePoint>(other).first(static_cast<std::size_t>(level + 1));
      h.gap = gap;
      // The opponent's previous move is what its V history shows (the online racer infers it).
      const int na = g.config.num_actions();
      if (level > 0) {
        const int last = joint[static_cast<std::size_t>(level - 1)];
        h.opp_prev_action = player == 0 ? last % na : last / na;
      }
      for (int a = 0; a < na; ++a) {
        WriteFeatures(g, layout, inf, a, offline);
        WriteFeatureRow(layout, level, h, a, online);
        ASSERT_EQ(online, offline) << g.game.infoset_name(inf) << " action " << a;
        ++checked;
      }
    }
    // A level the histories do not reach is refused.
    std::vector<ObjectivePoint> one(1);
    std::vector<double> g1(1, 0.0);
    FeatureHistory short_h{one, one, g1, -1};
    EXPECT_ANY_THROW(WriteFeatureRow(layout, 1, short_h, 0, online));
  }
  EXPECT_GT(checked, 2 * 4 * 2 * 17);
}

TEST(DatasetTest, ConfigHashOfTheCanonicalJson) {
  SolveOptions o;
  o.cfr = CfrOptions::Plus();
  o.check_every = 50;
  const std::string want =
      "{\"cfr\":{\"alternating_updates\":true,\"linear_averaging\":true,\"regret_matching_plus\":true},"
      "\"check_every\":50,\"game\":{\"horizon_s\":32.0,\"num_objectives\":2,\"num_segments\":4,\"step\":1.0},"
      "\"max_iterations\":10000,\"target_nash_conv\":0.001}";
  EXPECT_EQ(GameStageConfigJson(ObjectiveGameConfig{}, o).dump(), want);
  EXPECT_EQ(GameStageConfigHash(ObjectiveGameConfig{}, o), io::Sha256Hex(want));
  ObjectiveGameConfig other;
  other.step = 0.5;
  EXPECT_NE(GameStageConfigHash(other, o), GameStageConfigHash(ObjectiveGameConfig{}, o));
}

TEST(DatasetTest, WritesNpyFilesAndSidecarWithHashes) {
  const fs::path dir = fs::temp_directory_path() / "gtos_dataset_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const ObjectivePoint zero;
  const ObjectiveGame g = Game(2, 1, zero, zero);
  SolveOptions o;
  o.target_nash_conv = 1e-2;
  const TreeSolution s = SolveObjectiveGame(g, o);
  RegretDataset d(g.config, FeatureKind::kRaceGap);
  d.AddTree(7, g, s, 5);
  d.AddTree(8, g, s, 5);
  ASSERT_EQ(d.rows(), 8);  // 2 trees × 2 infosets × 2 actions
  const nlohmann::json side = d.Write(dir, "cafe");

  const io::NpyArray feat = io::ReadNpy(dir / "regret_features.npy");
  EXPECT_EQ(feat.dtype, io::NpyDtype::kFloat32);
  EXPECT_EQ(feat.rows, 8u);
  EXPECT_EQ(feat.cols, 12u);  // 4mk + 2k + m with k = 1, m = 2
  const io::NpyArray meta = io::ReadNpy(dir / "regret_meta.npy");
  EXPECT_EQ(meta.dtype, io::NpyDtype::kInt32);
  ASSERT_EQ(meta.cols, 6u);
  std::int32_t row5[6];
  std::memcpy(row5, meta.data.data() + 5 * 6 * 4, sizeof(row5));
  // Row 5: tree 8, infoset 0 (player 0, level 0), action 1, segment node 0.
  EXPECT_EQ(row5[0], 8);
  EXPECT_EQ(row5[1], 0);
  EXPECT_EQ(row5[2], 0);
  EXPECT_EQ(row5[3], 0);
  EXPECT_EQ(row5[4], 1);
  EXPECT_EQ(row5[5], 0);
  const io::NpyArray tgt = io::ReadNpy(dir / "regret_targets.npy");
  float t1;
  std::memcpy(&t1, tgt.data.data() + 4, 4);
  EXPECT_EQ(t1, static_cast<float>(s.target[1]));

  EXPECT_EQ(side["counts"]["rows"], 8);
  EXPECT_EQ(side["config_hash"], "cafe");
  EXPECT_EQ(side["features"]["size"], 12);
  for (const char* key : {"features", "targets", "aux", "meta"}) {
    const std::string file = side["files"][key]["file"];
    EXPECT_EQ(side["files"][key]["sha256"], io::Sha256File(dir / file)) << key;
  }
  EXPECT_EQ(side["trees"].size(), 2u);
  EXPECT_EQ(side["trees"][0]["tree"], 7);
  // The sidecar on disk is the returned JSON; no temporary files are left.
  EXPECT_EQ(nlohmann::json::parse(ReadFileText(dir / "regret_dataset.json")), side);
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 5);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gtos::game
