// The race stage end to end on a tiny run: synthesize (with fresh evaluation subsets), enumerate,
// train (a few epochs), then the head-to-head online races of the GT and the non-GT ego from the
// same side-by-side starts: statistics per ego variant recomputed by hand from games.csv, thread
// independence, the replay, mirrored starts, fresh agents, the unseen Frenet opponent, and the
// seen and unseen maps of one run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/core/error.h"
#include "common/objective/population_file.h"
#include "common/stats/ttest.h"
#include "common/tasks/enumerate_task.h"
#include "common/tasks/race_task.h"
#include "common/stages/race.h"
#include "coordinator/enumerate.h"
#include "coordinator/race_stage.h"
#include "coordinator/run_dir.h"
#include "coordinator/synthesize.h"
#include "coordinator/train_stage.h"
#include "tests/support/test_paths.h"
#include "tests/coordinator/with_config.h"

namespace gtos::coord {
namespace {

using config::ParseConfig;
using stages::RaceOpponentKinds;
using stages::RaceSection;
using config::RunConfig;

namespace fs = std::filesystem;

RunConfig Tiny() {
  return ParseConfig(
      "run: {seed: 3, track: Spielberg}\n"
      "synthesize: {generations: 2, population: 12, scenarios: 3, segment_s: 3.0, dpp_size: 2, eval_dpp_size: 2,"
      " d_near: 3.0}\n"
      "enumerate: {segments: 3, horizon_s: 3.0, lidar_hz: 10.0, start: fixed}\n"
      "race: {lines: 1, sides: 2, opponents: 'non_gt,random'}\n"
      "train: {epochs: 5, hidden: [16], batch_size: 32}\n",
      "tiny");
}

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A run directory with population, dataset and model (built once for the tests below).
const fs::path& TinyRun() {
  static const fs::path dir = [] {
    const fs::path d = testing::MakeTempDir("race-stage");
    const RunConfig c = Tiny();
    PrepareRunDir(c, d);
    StageContext s;
    s.run_dir = d;
    s.deploy_dir = testing::TracksDir().parent_path();
    s.lut_path = testing::TestLutPath();
    s.progress = false;
    EXPECT_TRUE(RunSynthesis(With(c, s)).finished);
    StageContext e;
    e.run_dir = d;
    e.deploy_dir = s.deploy_dir;
    e.lut_path = s.lut_path;
    e.progress = false;
    RunEnumeration(With(c, e));
    StageContext t;
    t.run_dir = d;
    t.progress = false;
    RunTrainStage(With(c, t));
    return d;
  }();
  return dir;
}

StageContext Options(const fs::path& run) {
  StageContext o;
  o.run_dir = run;
  o.deploy_dir = testing::TracksDir().parent_path();
  o.lut_path = testing::TestLutPath();
  o.progress = false;
  return o;
}

nlohmann::json RunRaces(const RunConfig& c, const fs::path& run, int workers) {
  StageContext o = Options(run);
  o.workers = workers;
  const nlohmann::json all = RunRaceStage(With(c, o));
  EXPECT_EQ(all["tracks"].size(), 1u);
  return all["tracks"][0];
}

std::vector<std::vector<std::string>> CsvRows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream l(line);
    while (std::getline(l, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

// The race client's replay of one start of the stage (common/tasks/race_task.h).
tasks::RaceReplay Replay(const RunConfig& c, const StageContext& o, int start, int every,
                         const StepObserver& observer = {}) {
  const fs::path track = config::ResolveTrack(o.race_track.empty() ? c.run.track : o.race_track, o.deploy_dir);
  const fs::path model = o.model.empty() ? o.run_dir / "model" / "regret_mlp.gtosnn" : o.model;
  return tasks::ReplayRaceStart(c, o.run_dir / "population.csv", track, o.lut_path, model, start, every, observer);
}

TEST(RaceStageTest, PerVariantStatisticsByHandAndIndependentOfTheThreadCount) {
  const fs::path run = TinyRun();
  nlohmann::json a = RunRaces(Tiny(), run, 1);
  const std::string games1 = Bytes(run / "race" / "games.csv");
  nlohmann::json b = RunRaces(Tiny(), run, 2);
  EXPECT_EQ(Bytes(run / "race" / "games.csv"), games1);
  a.erase("wall_s");
  b.erase("wall_s");
  EXPECT_EQ(a, b);
  // 2 opponent kinds x 2 ego variants x 2 opponent variants x 2 sides x 1 line; 3 decisions
  // (enumerate.segments), the tree's 2 reported too.
  EXPECT_EQ(a["starts"], 16);
  EXPECT_EQ(a["races"], 32);
  EXPECT_EQ(a["decisions_per_race"], 3);
  EXPECT_EQ(a["segments_per_race"], 4);
  EXPECT_EQ(a["decisions_reported"], (nlohmann::json{3, 2}));
  EXPECT_EQ(a["start"], "side_by_side");
  const auto rows = CsvRows(games1);
  ASSERT_EQ(rows.size(), 17u);
  ASSERT_EQ(rows[0].size(), 22u);
  EXPECT_EQ(rows[0][8], "gt_gap_m");
  EXPECT_EQ(rows[0][15], "gt_gap_tree_m");
  EXPECT_EQ(rows[0][20], "control_gap_m");
  for (const char* kind : {"non_gt", "random"}) {
    const nlohmann::json& k = a["per_opponent_kind"][kind];
    std::map<int, std::pair<double, double>> wins;  // ego index -> (GT wins, non-GT wins)
    std::map<int, double> control_wins;             // ego index -> control wins
    std::map<int, int> starts;
    int games = 0, actions = 0, differs = 0;
    for (std::size_t r = 1; r < rows.size(); ++r) {
      if (rows[r][0] != kind) continue;
      ++games;
      // The win column is the sign of the gap; a race that ended early made fewer decisions.
      EXPECT_EQ(rows[r][9] == "1", std::stod(rows[r][8]) > 0.0);
      EXPECT_EQ(rows[r][12] == "1", std::stod(rows[r][11]) > 0.0);
      const int ego = std::stoi(rows[r][1]);
      wins[ego].first += rows[r][9] == "1";
      wins[ego].second += rows[r][12] == "1";
      EXPECT_EQ(rows[r][21] == "1", std::stod(rows[r][20]) > 0.0);
      control_wins[ego] += rows[r][21] == "1";
      ++starts[ego];
      differs += rows[r][9] != rows[r][12];
      std::istringstream acts(rows[r][14]);
      int x, n = 0;
      while (acts >> x) {
        EXPECT_GE(x, 0);
        EXPECT_LT(x, 4);
        ++n;
      }
      if (rows[r][10] == "0") EXPECT_EQ(n, 3) << "a race without a collision makes every decision";
      actions += n;
    }
    EXPECT_EQ(k["games"], games);
    EXPECT_EQ(games, 8);
    std::vector<double> gt, ng, ctl;
    for (const auto& [ego, w] : wins) {
      gt.push_back(w.first / starts[ego]);
      ng.push_back(w.second / starts[ego]);
      ctl.push_back(control_wins[ego] / starts[ego]);
    }
    // The control ego (race.control_action 0 at every decision): its per-variant win rates.
    EXPECT_EQ(k["control"]["variant_win_rates"].get<std::vector<double>>(), ctl);
    ASSERT_EQ(gt.size(), 2u);
    EXPECT_EQ(k["ego_variants"], 2);
    EXPECT_DOUBLE_EQ(k["gt_win_rate_by_variant"]["mean"].get<double>(), stats::Mean(gt));
    EXPECT_DOUBLE_EQ(k["non_gt_win_rate_by_variant"]["sd"].get<double>(), stats::SampleStdDev(ng));
    EXPECT_EQ(k["variant_win_rates"]["gt"].get<std::vector<double>>(), gt);
    const nlohmann::json& t = k["win_ttest_over_variants"];
    EXPECT_EQ(t["n"], 2);  // paired over variants, not over the 8 starts
    const stats::PairedTTestResult want = stats::PairedTTest(gt, ng);
    if (t["mean_diff"].is_number()) EXPECT_DOUBLE_EQ(t["mean_diff"].get<double>(), want.mean_diff);
    EXPECT_EQ(k["win_ttest_paired"]["n"], 8);  // the per-start test, secondary
    EXPECT_DOUBLE_EQ(k["outcome_differs_rate"].get<double>(), differs / 8.0);
    int counted = 0;
    for (int c : k["gt_action_counts"]) counted += c;
    EXPECT_EQ(counted, actions);
    EXPECT_TRUE(k["by_decisions"].contains("2"));
    EXPECT_TRUE(k["by_decisions"].contains("3"));
  }
  EXPECT_TRUE(fs::is_regular_file(run / "figures" / "race_win_rates.png"));
  EXPECT_TRUE(fs::is_regular_file(run / "figures" / "race_decisions.png"));
}

TEST(RaceStageTest, EgosAndNonGtOpponentsAreFreshAgentsOfTheNearOptimalSet) {
  const fs::path run = TinyRun();
  const objective::Population p = objective::ReadPopulation(run / "population.csv");
  ASSERT_EQ(p.dpp3.size(), 2u);
  ASSERT_EQ(p.dpp4.size(), 2u);
  std::set<int> training(p.dpp1.begin(), p.dpp1.end());
  training.insert(p.dpp2.begin(), p.dpp2.end());
  const std::set<int> no(p.near_optimal.begin(), p.near_optimal.end());
  for (int id : p.dpp3) {
    EXPECT_FALSE(training.count(id)) << id;
    EXPECT_TRUE(no.count(id)) << id;
  }
  for (int id : p.dpp4) EXPECT_FALSE(training.count(id)) << id;
  RunRaces(Tiny(), run, 2);
  const auto rows = CsvRows(Bytes(run / "race" / "games.csv"));
  for (std::size_t r = 1; r < rows.size(); ++r) {
    EXPECT_TRUE(std::count(p.dpp3.begin(), p.dpp3.end(), std::stoi(rows[r][2])));
    if (rows[r][0] == "non_gt") EXPECT_TRUE(std::count(p.dpp4.begin(), p.dpp4.end(), std::stoi(rows[r][4])));
  }
}

TEST(RaceStageTest, SideBySideStartsAreMirrorImages) {
  const fs::path run = TinyRun();
  const RunConfig c = Tiny();
  const tasks::RaceModel m(c, run / "population.csv", run / "objective_space.json",
                           testing::TrackDir("Spielberg"), testing::TestLutPath(), run / "model" / "regret_mlp.gtosnn");
  CarStart s0[2], s1[2];
  m.Starts(tasks::RaceStart{0, 0, 0, 0, 0}, s0);
  m.Starts(tasks::RaceStart{0, 0, 0, 1, 0}, s1);
  // Side 1 swaps the cars of side 0: the ego where the opponent was, and back.
  for (int car = 0; car < 2; ++car) {
    EXPECT_EQ(s1[car].x, s0[1 - car].x);
    EXPECT_EQ(s1[car].y, s0[1 - car].y);
    EXPECT_EQ(s1[car].yaw, s0[1 - car].yaw);
    EXPECT_EQ(s1[car].v, s0[1 - car].v);
  }
  // Both on one start line, across the planner line from each other at ±lateral_m, one heading.
  double x = 0, y = 0;
  m.world.line.line.PointAt(m.line_s[0], &x, &y);
  EXPECT_NEAR(0.5 * (s0[0].x + s0[1].x), x, 1e-12);
  EXPECT_NEAR(0.5 * (s0[0].y + s0[1].y), y, 1e-12);
  EXPECT_NEAR(std::hypot(s0[0].x - s0[1].x, s0[0].y - s0[1].y), 2 * c.Get<stages::RaceSection>().lateral_m, 1e-12);
  EXPECT_EQ(s0[0].yaw, s0[1].yaw);
  // Side 0 puts the ego on the left of the line's heading.
  EXPECT_GT(-std::sin(s0[0].yaw) * (s0[0].x - x) + std::cos(s0[0].yaw) * (s0[0].y - y), 0.0);
}

TEST(RaceStageTest, AReplayedStartIsTheStagesRaceWithItsPoses) {
  const fs::path run = TinyRun();
  RunRaces(Tiny(), run, 2);
  const auto rows = CsvRows(Bytes(run / "race" / "games.csv"));
  const StageContext o = Options(run);
  int steps = 0;
  for (int start : {0, 5, 15}) {
    const tasks::RaceReplay r =
        Replay(Tiny(), o, start, 10, [&](const World&, const RaceSnapshot&, const PlannerScratch&) { ++steps; });
    char gap[64];
    std::snprintf(gap, sizeof(gap), "%.17g", r.gt.gap_m);
    EXPECT_EQ(gap, rows[static_cast<std::size_t>(start) + 1][8]) << start;
    std::snprintf(gap, sizeof(gap), "%.17g", r.non_gt.gap_m);
    EXPECT_EQ(gap, rows[static_cast<std::size_t>(start) + 1][11]) << start;
    EXPECT_EQ(r.opponent_kind, rows[static_cast<std::size_t>(start) + 1][0]);
    ASSERT_FALSE(r.gt.trajectories[0].empty());
    EXPECT_EQ(r.gt.trajectories[0].size(), r.gt.trajectories[1].size());
    EXPECT_LE(r.gt.trajectories[0].back().t, r.gt.segment_end_s.back() + 1e-9);
    // The non-GT ego keeps its V; the GT ego's V moves by its actions.
    for (const auto& v : r.non_gt.ego.v) EXPECT_EQ(v, r.non_gt.ego.v.front());
    for (std::size_t a = 0; a < r.gt.ego.actions.size(); ++a) {
      EXPECT_EQ(r.gt.ego.v[a + 1],
                game::ApplyAction(r.gt.ego.v[a], r.gt.ego.actions[a], game::ObjectiveGameConfig{3, 2, 1.0, 3.0}));
    }
  }
  EXPECT_GT(steps, 3 * 100);  // every 10-ms step of the GT races (4 s each unless a collision)
  EXPECT_THROW(Replay(Tiny(), o, 16, 0), Error);
}

TEST(RaceStageTest, WithoutAModelItSaysWhichStageToRun) {
  const fs::path dir = testing::MakeTempDir("race-no-model");
  fs::copy_file(TinyRun() / "population.csv", dir / "population.csv");
  fs::copy_file(TinyRun() / "objective_space.json", dir / "objective_space.json");
  const StageContext o = Options(dir);
  try {
    RunRaceStage(With(Tiny(), o));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("run the train stage first"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "race"));
}

TEST(RaceStageTest, UnseenOpponentsArePlannersOfAnotherKindOutsideThePopulation) {
  const fs::path run = TinyRun();
  for (const char* unseen : {"frenet", "pursuit"}) {
    RunConfig c = Tiny();
    c.Get<stages::RaceSection>().opponents = "unseen";
    c.Get<stages::RaceSection>().unseen = unseen;
    const nlohmann::json r = RunRaces(c, run, 2);
    EXPECT_EQ(r["starts"], 8);  // 2 egos x 2 unseen variants x 2 sides
    EXPECT_EQ(r["unseen_opponent"], unseen);
    const auto rows = CsvRows(Bytes(run / "race" / "games.csv"));
    ASSERT_EQ(rows.size(), 9u);
    for (std::size_t i = 1; i < rows.size(); ++i) {
      EXPECT_EQ(rows[i][0], "unseen");
      EXPECT_EQ(rows[i][4], "-1");  // not a population id
    }
    const tasks::RaceReplay rep = Replay(c, Options(run), 3, 10);
    EXPECT_EQ(rep.opp_id, -1);
    ASSERT_FALSE(rep.gt.trajectories[1].empty());
    EXPECT_GT(std::hypot(rep.gt.trajectories[1].back().x - rep.gt.trajectories[1].front().x,
                         rep.gt.trajectories[1].back().y - rep.gt.trajectories[1].front().y),
              1.0)
        << unseen;  // the unseen opponent drives
  }
}

// Seen and unseen maps in one run: race.tracks; the unseen map's outputs go to race_<track>/ and
// figures/race_<track>_*.png.
TEST(RaceStageTest, SeenAndUnseenMapsInOneRun) {
  const fs::path run = TinyRun();
  RunConfig c = Tiny();
  c.Get<stages::RaceSection>().opponents = "non_gt";
  c.Get<stages::RaceSection>().tracks = "Spielberg,Oschersleben";
  EXPECT_EQ(RaceStageFolder(c, "Spielberg"), "race");
  EXPECT_EQ(RaceStageFolder(c, "Oschersleben"), "race_Oschersleben");
  const nlohmann::json all = RunRaceStage(With(c, Options(run)));
  ASSERT_EQ(all["tracks"].size(), 2u);
  EXPECT_EQ(all["tracks"][0]["seen_track"], true);
  EXPECT_EQ(all["tracks"][1]["track"], "Oschersleben");
  EXPECT_EQ(all["tracks"][1]["seen_track"], false);
  EXPECT_EQ(all["tracks"][1]["starts"], 8);
  EXPECT_EQ(CsvRows(Bytes(run / "race_Oschersleben" / "games.csv")).size(), 9u);
  EXPECT_TRUE(fs::is_regular_file(run / "figures" / "race_Oschersleben_win_rates.png"));
  StageContext o = Options(run);
  o.race_track = "NoSuchTrack";
  EXPECT_THROW(RunRaceStage(With(c, o)), Error);
}

TEST(RaceStageTest, OpponentKindsAndTracksAreChecked) {
  EXPECT_EQ(RaceOpponentKinds(RaceSection{}), (std::vector<std::string>{"non_gt", "random", "unseen"}));
  RaceSection r;
  r.opponents = "random";
  EXPECT_EQ(RaceOpponentKinds(r), std::vector<std::string>{"random"});
  for (const char* bad : {"non_gt,gt", "random,random", ""}) {
    r.opponents = bad;
    EXPECT_THROW(RaceOpponentKinds(r), Error) << bad;
  }
  EXPECT_THROW(ParseConfig("race: {opponents: 'gt'}\n", "cfg.yaml"), Error);
  EXPECT_THROW(ParseConfig("race: {tracks: [Spielberg, Spielberg]}\n", "cfg.yaml"), Error);
  EXPECT_THROW(ParseConfig("race: {start: grid}\n", "cfg.yaml"), Error);
  EXPECT_THROW(ParseConfig("race: {decisions: 5}\n", "cfg.yaml"), Error);  // > enumerate.segments
  const RunConfig two = ParseConfig("race: {tracks: [Spielberg, Monza]}\n", "cfg.yaml");
  EXPECT_EQ(stages::RaceTracks(two), (std::vector<std::string>{"Spielberg", "Monza"}));
  EXPECT_EQ(ParseConfig(config::ToYaml(two), "canonical"), two);
}

}  // namespace
}  // namespace gtos::coord
