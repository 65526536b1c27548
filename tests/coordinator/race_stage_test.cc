// The race stage end to end on a tiny run: synthesize, enumerate, train (a few epochs), then the
// head-to-head online races of the GT and the non-GT ego from the same starts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/core/error.h"
#include "coordinator/enumerate.h"
#include "coordinator/run_dir.h"
#include "coordinator/race_stage.h"
#include "coordinator/synthesize.h"
#include "coordinator/train_stage.h"
#include "common/tasks/race_task.h"
#include "tests/support/test_paths.h"

namespace gtos::coord {
namespace {

using config::ParseConfig;
using config::RaceOpponentKinds;
using config::RaceSection;
using config::RunConfig;

namespace fs = std::filesystem;

RunConfig Tiny() {
  return ParseConfig(
      "run: {seed: 3, track: Spielberg}\n"
      "synthesize: {generations: 2, population: 8, scenarios: 3, segment_s: 3.0, dpp_size: 2}\n"
      "enumerate: {segments: 3, horizon_s: 3.0, lidar_hz: 10.0, start: fixed}\n"
      "race: {lines: 1, sides: 2}\n"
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
    SynthesisOptions s;
    s.run_dir = d;
    s.deploy_dir = testing::TracksDir().parent_path();
    s.lut_path = testing::TestLutPath();
    s.progress = false;
    EXPECT_TRUE(RunSynthesis(c, s).finished);
    EnumerationOptions e;
    e.run_dir = d;
    e.deploy_dir = s.deploy_dir;
    e.lut_path = s.lut_path;
    e.progress = false;
    RunEnumeration(c, e);
    TrainStageOptions t;
    t.run_dir = d;
    t.progress = false;
    RunTrainStage(c, t);
    return d;
  }();
  return dir;
}

RaceStageOptions Options(const fs::path& run) {
  RaceStageOptions o;
  o.run_dir = run;
  o.deploy_dir = testing::TracksDir().parent_path();
  o.lut_path = testing::TestLutPath();
  o.progress = false;
  return o;
}

nlohmann::json RunRaces(const fs::path& run, int workers) {
  RaceStageOptions o = Options(run);
  o.workers = workers;
  return RunRaceStage(Tiny(), o);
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
tasks::RaceReplay Replay(const RunConfig& c, const RaceStageOptions& o, int start, int every,
                         const StepObserver& observer = {}) {
  const fs::path track = config::ResolveTrack(o.track.empty() ? c.run.track : o.track, o.deploy_dir);
  const fs::path model = o.model.empty() ? o.run_dir / "model" / "regret_mlp.gtosnn" : o.model;
  return tasks::ReplayRaceStart(c, o.run_dir / "population.csv", track, o.lut_path, model, start, every, observer);
}

TEST(RaceStageTest, PairedRacesAreCountedTestedAndIndependentOfTheThreadCount) {
  const fs::path run = TinyRun();
  nlohmann::json a = RunRaces(run, 1);
  const std::string games1 = Bytes(run / "race" / "games.csv");
  nlohmann::json b = RunRaces(run, 2);
  EXPECT_EQ(Bytes(run / "race" / "games.csv"), games1);
  a.erase("wall_s");
  b.erase("wall_s");
  EXPECT_EQ(a, b);
  // 2 opponent kinds x 2 ego variants x 2 opponent variants x 2 sides x 1 line.
  EXPECT_EQ(a["starts"], 16);
  EXPECT_EQ(a["races"], 32);
  EXPECT_EQ(a["decisions_per_race"], 2);
  const auto rows = CsvRows(games1);
  ASSERT_EQ(rows.size(), 17u);
  ASSERT_EQ(rows[0].size(), 15u);
  EXPECT_EQ(rows[0][8], "gt_gap_m");
  for (const char* kind : {"non_gt", "random"}) {
    const nlohmann::json& k = a["per_opponent_kind"][kind];
    int games = 0, gt_wins = 0, ng_wins = 0, actions = 0;
    for (std::size_t r = 1; r < rows.size(); ++r) {
      if (rows[r][0] != kind) continue;
      ++games;
      // The win column is the sign of the gap; a race that ended early made fewer decisions.
      EXPECT_EQ(rows[r][9] == "1", std::stod(rows[r][8]) > 0.0);
      EXPECT_EQ(rows[r][12] == "1", std::stod(rows[r][11]) > 0.0);
      gt_wins += rows[r][9] == "1";
      ng_wins += rows[r][12] == "1";
      std::istringstream acts(rows[r].size() > 14 ? rows[r][14] : "");
      int x, n = 0;
      while (acts >> x) {
        EXPECT_GE(x, 0);
        EXPECT_LT(x, 4);
        ++n;
      }
      if (rows[r][10] == "0") EXPECT_EQ(n, 2) << "a race without a collision makes every decision";
      actions += n;
    }
    EXPECT_EQ(k["games"], games);
    EXPECT_EQ(games, 8);
    EXPECT_DOUBLE_EQ(k["gt_win_rate"].get<double>(), gt_wins / 8.0);
    EXPECT_DOUBLE_EQ(k["non_gt_win_rate"].get<double>(), ng_wins / 8.0);
    int counted = 0;
    for (int c : k["gt_action_counts"]) counted += c;
    EXPECT_EQ(counted, actions);
    EXPECT_EQ(k["win_ttest_paired"]["n"], 8);
  }
  EXPECT_TRUE(fs::is_regular_file(run / "figures" / "race_win_rates.png"));
  EXPECT_TRUE(fs::is_regular_file(run / "figures" / "race_decisions.png"));
}

TEST(RaceStageTest, AReplayedStartIsTheStagesRaceWithItsPoses) {
  const fs::path run = TinyRun();
  RunRaces(run, 2);
  const auto rows = CsvRows(Bytes(run / "race" / "games.csv"));
  const RaceStageOptions o = Options(run);
  int steps = 0;
  for (int start : {0, 5, 15}) {
    const tasks::RaceReplay r = Replay(Tiny(), o, start, 10, [&](const World&, const RaceSnapshot&, const PlannerScratch&) { ++steps; });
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
    for (const auto& v : r.non_gt.ego_v) EXPECT_EQ(v, r.non_gt.ego_v.front());
    for (std::size_t a = 0; a < r.gt.actions.size(); ++a) {
      EXPECT_EQ(r.gt.ego_v[a + 1], game::ApplyAction(r.gt.ego_v[a], r.gt.actions[a], game::ObjectiveGameConfig{3, 2, 1.0, 3.0}));
    }
  }
  EXPECT_GT(steps, 3 * 100);  // every 10-ms step of the GT races (3 s each unless a collision)
  EXPECT_THROW(Replay(Tiny(), o, 16, 0), Error);
}

TEST(RaceStageTest, WithoutAModelItSaysWhichStageToRun) {
  const fs::path dir = testing::MakeTempDir("race-no-model");
  fs::copy_file(TinyRun() / "population.csv", dir / "population.csv");
  const RaceStageOptions o = Options(dir);
  try {
    RunRaceStage(Tiny(), o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("run the train stage first"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "race"));
}

TEST(RaceStageTest, UnseenOpponentsArePursuitDriversOutsideThePopulation) {
  const fs::path run = TinyRun();
  RunConfig c = Tiny();
  c.race.opponents = "unseen";
  RaceStageOptions o = Options(run);
  const nlohmann::json r = RunRaceStage(c, o);
  EXPECT_EQ(r["starts"], 8);  // 2 egos x 2 unseen variants x 2 sides
  const auto rows = CsvRows(Bytes(run / "race" / "games.csv"));
  ASSERT_EQ(rows.size(), 9u);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i][0], "unseen");
    EXPECT_EQ(rows[i][4], "-1");  // not a population id
  }
  EXPECT_EQ(r["per_opponent_kind"]["unseen"]["games"], 8);
  const tasks::RaceReplay rep = Replay(c, o, 3, 10);
  EXPECT_EQ(rep.opponent_kind, "unseen");
  EXPECT_EQ(rep.opp_id, -1);
  ASSERT_FALSE(rep.gt.trajectories[1].empty());
  EXPECT_GT(std::hypot(rep.gt.trajectories[1].back().x - rep.gt.trajectories[1].front().x,
                       rep.gt.trajectories[1].back().y - rep.gt.trajectories[1].front().y),
            1.0);  // the unseen opponent drives
}

// An unseen-map experiment: the run's population and model race on another track; the outputs
// go to race_<track>/ and figures/race_<track>_*.png, the run's own race/ is left alone.
TEST(RaceStageTest, AnotherTrackIsAnUnseenMapExperimentWithItsOwnOutputs) {
  const fs::path run = TinyRun();
  RunConfig c = Tiny();
  c.race.opponents = "non_gt";
  RaceStageOptions o = Options(run);
  EXPECT_EQ(RaceStageFolder(c, o), "race");
  o.track = "Spielberg";
  EXPECT_EQ(RaceStageFolder(c, o), "race");
  o.track = "Oschersleben";
  EXPECT_EQ(RaceStageFolder(c, o), "race_Oschersleben");
  const nlohmann::json r = RunRaceStage(c, o);
  EXPECT_EQ(r["track"], "Oschersleben");
  EXPECT_EQ(r["seen_track"], false);
  EXPECT_EQ(r["starts"], 8);
  EXPECT_EQ(CsvRows(Bytes(run / "race_Oschersleben" / "games.csv")).size(), 9u);
  EXPECT_TRUE(fs::is_regular_file(run / "figures" / "race_Oschersleben_win_rates.png"));
  o.track = "NoSuchTrack";
  EXPECT_THROW(RunRaceStage(c, o), Error);
}

TEST(RaceStageTest, OpponentKindsAreChecked) {
  EXPECT_EQ(RaceOpponentKinds(RaceSection{}), (std::vector<std::string>{"non_gt", "random"}));
  {
    RaceSection all;
    all.opponents = "non_gt, random, unseen";
    EXPECT_EQ(RaceOpponentKinds(all), (std::vector<std::string>{"non_gt", "random", "unseen"}));
  }
  RaceSection r;
  r.opponents = "random";
  EXPECT_EQ(RaceOpponentKinds(r), std::vector<std::string>{"random"});
  for (const char* bad : {"non_gt,gt", "random,random", ""}) {
    r.opponents = bad;
    EXPECT_THROW(RaceOpponentKinds(r), Error) << bad;
  }
  EXPECT_THROW(ParseConfig("race: {opponents: 'gt'}\n", "cfg.yaml"), Error);
}

}  // namespace
}  // namespace gtos::coord
