// The game-tree stage end to end on a tiny run: synthesize a population, enumerate the
// P_DPP1 x P_DPP2 trees on the racing simulator, solve them with CFR, write the dataset.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <nlohmann/json.hpp>

#include "common/core/csv.h"
#include "common/core/error.h"
#include "coordinator/enumerate.h"
#include "coordinator/run_dir.h"
#include "coordinator/synthesize.h"
#include "tests/support/test_paths.h"
#include "tests/coordinator/with_config.h"

namespace gtos::coord {
namespace {

using config::ParseConfig;
using config::RunConfig;

RunConfig Tiny(const std::string& enumerate_extra = "") {
  return ParseConfig(
      "run: {seed: 3, track: Spielberg}\n"
      "synthesize: {generations: 2, population: 8, scenarios: 3, segment_s: 3.0, dpp_size: 2, eval_dpp_size: 0}\n"
      "enumerate: {segments: 2, horizon_s: 2.0, lidar_hz: 10.0" + enumerate_extra + "}\n",
      "tiny");
}

std::string Bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::filesystem::path RunTiny(int workers, const std::string& enumerate_extra = "") {
  const auto dir = testing::MakeTempDir("enumerate");
  const RunConfig c = Tiny(enumerate_extra);
  PrepareRunDir(c, dir);
  StageContext s;
  s.run_dir = dir;
  s.deploy_dir = testing::TracksDir().parent_path();
  s.lut_path = testing::TestLutPath();
  s.workers = 2;
  s.progress = false;
  EXPECT_TRUE(RunSynthesis(With(c, s)).finished);
  StageContext e;
  e.run_dir = dir;
  e.deploy_dir = s.deploy_dir;
  e.lut_path = s.lut_path;
  e.workers = workers;
  e.progress = false;
  const EnumerationSummary sum = RunEnumeration(With(c, e));
  // 2 x 2 DPP pairs; m = 2, k = 2: 16 games a tree; a subtree task replays the root segment.
  EXPECT_EQ(sum.trees, 4);
  EXPECT_EQ(sum.games, 4 * 16);
  EXPECT_EQ(sum.segments_naive, 4 * 16 * 2);
  EXPECT_LE(sum.segments_simulated, 4 * 16 * 2);
  EXPECT_LE(sum.max_nash_conv, 1e-3 + 1e-12);  // every tree solved to the target
  return dir;
}

TEST(EnumerateTest, DatasetIsCompleteAndIndependentOfTheWorkerCount) {
  const auto a = RunTiny(1), b = RunTiny(2);
  for (const char* f : {"regret_features.npy", "regret_targets.npy", "regret_meta.npy", "regret_aux.npy",
                        "regret_dataset.json"}) {
    EXPECT_EQ(Bytes(a / "dataset" / f), Bytes(b / "dataset" / f)) << f;
  }
  const nlohmann::json side = nlohmann::json::parse(Bytes(a / "dataset" / "regret_dataset.json"));
  const nlohmann::json report = nlohmann::json::parse(Bytes(a / "enumerate" / "report.json"));
  // One decision point: each tree has player 0's root infoset and player 1's, 4 actions each.
  EXPECT_EQ(report["dataset_rows"].get<int>(), 4 * 2 * 4);
  EXPECT_EQ(report["per_tree"].size(), 4u);
  EXPECT_EQ(report["segments_per_tree_prefix_shared"].get<int>(), 17);
  EXPECT_FALSE(side.empty());
  // Every tree is a pair of a P_DPP1 and a P_DPP2 genome of population.csv.
  CsvOptions o;
  o.header_row = true;
  const NumericTable pop = ReadNumericCsv(a / "population.csv", o);
  for (const auto& t : report["per_tree"]) {
    EXPECT_EQ(pop.at(t["ego_id"].get<std::size_t>(), 17), 1.0);
    EXPECT_EQ(pop.at(t["opp_id"].get<std::size_t>(), 18), 1.0);
  }
}

// start: random draws an arc length per pair; start: fixed puts every pair at start_s_m (the
// race start), the leader gap_m ahead. Which car leads is drawn per pair either way, from the
// same stream, so the two runs have the same leaders.
TEST(EnumerateTest, FixedStartPutsEveryTreeAtTheRaceStart) {
  const auto random = nlohmann::json::parse(Bytes(RunTiny(2) / "enumerate" / "report.json"));
  const auto fixed = nlohmann::json::parse(
      Bytes(RunTiny(2, ", start: fixed, start_s_m: 12.5, gap_m: 3.0") / "enumerate" / "report.json"));
  ASSERT_EQ(random["per_tree"].size(), fixed["per_tree"].size());
  std::set<double> random_starts;
  for (std::size_t t = 0; t < fixed["per_tree"].size(); ++t) {
    const auto& f = fixed["per_tree"][t];
    const auto& r = random["per_tree"][t];
    const double fe = f["ego_start_s_m"].get<double>(), fo = f["opp_start_s_m"].get<double>();
    EXPECT_EQ(std::min(fe, fo), 12.5) << t;
    EXPECT_EQ(std::max(fe, fo), 15.5) << t;
    const double re = r["ego_start_s_m"].get<double>(), ro = r["opp_start_s_m"].get<double>();
    EXPECT_NEAR(std::abs(re - ro), 4.0, 1e-9) << t;  // the default gap
    EXPECT_EQ(fe > fo, re > ro) << t;                // same leader
    random_starts.insert(std::min(re, ro));
  }
  EXPECT_EQ(random_starts.size(), random["per_tree"].size());  // a different place per pair
}

TEST(EnumerateTest, WithoutAPopulationItSaysWhichStageToRun) {
  const auto dir = testing::MakeTempDir("enumerate-empty");
  StageContext e;
  e.run_dir = dir;
  e.deploy_dir = testing::TracksDir().parent_path();
  try {
    RunEnumeration(With(Tiny(), e));
    FAIL() << "no error";
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("run the synthesize stage first"), std::string::npos);
  }
}

}  // namespace
}  // namespace gtos::coord
