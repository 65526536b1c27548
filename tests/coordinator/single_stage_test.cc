// Table 1 (issue 15): the single-agent trials and the single stage on a tiny run. Oracles: every
// agent gets exactly the starts (and LiDAR noise seeds) PPO's own trials draw
// (rl::RunPolicyTrials), the default lattice agent and the Frenet planner drive 2 clean laps from
// each of them, a result is a pure function of the task (threads do not matter), the table's
// cells are recomputed by hand from trials.csv, and a rerun with the same spec trains no PPO.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/core/error.h"
#include "common/core/random.h"
#include "common/jobs/runtime.h"
#include "common/rl/racing_env.h"
#include "common/tasks/single_task.h"
#include "coordinator/run_dir.h"
#include "coordinator/single_stage.h"
#include "coordinator/synthesize.h"
#include "tests/support/test_paths.h"
#include "tests/coordinator/with_config.h"

namespace gtos::coord {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Runs the trials of `agents` on the given shipped tracks in process (one task per agent-track).
std::vector<tasks::SingleResult> Trials(const std::vector<std::string>& track_names, const json& agents, int trials,
                                        std::uint64_t seed, int threads) {
  jobs::JobSpec job;
  job.run_id = "t";
  job.job_id = "t/single/0";
  job.kind = tasks::kKindSingleTrials;
  json tracks = json::array();
  for (const std::string& t : track_names) {
    for (const jobs::AssetFile& a : jobs::TrackAssets(testing::TracksDir() / t)) job.assets.push_back(a);
    tracks.push_back("track/" + t);
  }
  job.spec = json{{"tracks", tracks}, {"trials", trials}, {"laps", 2}, {"seed", seed}, {"agents", agents}}.dump();
  const int n = static_cast<int>(agents.size() * track_names.size());
  jobs::LocalJobExecutor ex(threads, jobs::JobEnvironment{testing::TestLutPath(), false});
  std::vector<std::string> payloads;
  for (int i = 0; i < n; ++i) payloads.push_back(jobs::EncodeTaskIndex(static_cast<std::uint32_t>(i)));
  std::vector<tasks::SingleResult> out;
  for (const std::string& r : ex.Run(job, payloads, {})) out.push_back(tasks::DecodeSingleResult(r));
  return out;
}

TEST(SingleTrialsTest, DefaultLatticeAgentAndFrenetDriveCleanLapsFromPposStarts) {
  const json agents = json::array({{{"name", "default"}, {"kind", "lattice"}, {"theta", AgentParams{}.theta}},
                                   {{"name", "frenet"}, {"kind", "frenet"}}});
  const std::vector<std::string> tracks = {"Spielberg", "Oschersleben", "Monza", "MoscowRaceway"};
  const int trials = 2;
  const std::uint64_t seed = 77;
  const std::vector<tasks::SingleResult> res = Trials(tracks, agents, trials, seed, 2);
  ASSERT_EQ(res.size(), agents.size() * tracks.size());
  for (std::size_t i = 0; i < res.size(); ++i) {
    const tasks::SingleResult& r = res[i];
    EXPECT_EQ(r.agent, static_cast<int>(i / tracks.size()));
    EXPECT_EQ(r.track, static_cast<int>(i % tracks.size()));
    const std::string& name = tracks[static_cast<std::size_t>(r.track)];
    const TrackModel track = TrackModel::Load(testing::TracksDir() / name);
    rl::RacingEnvConfig env;
    const rl::RacingEnv e(track, env);
    ASSERT_EQ(r.trials.size(), static_cast<std::size_t>(trials));
    for (const tasks::SingleTrial& t : r.trials) {
      // The start PPO's trial t gets (rl::RunPolicyTrials: DrawStart from DeriveSeed(seed, t)).
      Rng rng(DeriveSeed(seed, static_cast<std::uint64_t>(t.trial)));
      const CarStart s = e.DrawStart(&rng);
      EXPECT_EQ(t.start_x, s.x);
      EXPECT_EQ(t.start_y, s.y);
      EXPECT_EQ(t.start_yaw, s.yaw);
      EXPECT_TRUE(t.success) << agents[static_cast<std::size_t>(r.agent)]["name"] << " on " << name << " trial " << t.trial
                             << ": collision " << t.collision << ", laps " << t.laps_completed;
      EXPECT_FALSE(t.collision);
      EXPECT_EQ(t.laps_completed, 2);
      // Two laps of at least the track's length at under 20 m/s, and within the time limit.
      EXPECT_GT(t.race_time, 2.0 * track.length() / 20.0);
      EXPECT_LT(t.race_time, env.TimeLimit(track));
    }
  }
  // A pure function of the task: one thread gives the same bytes.
  const std::vector<tasks::SingleResult> one = Trials({"Spielberg"}, agents, 1, seed, 1);
  EXPECT_EQ(one[0].trials[0].race_time, res[0].trials[0].race_time);
  EXPECT_EQ(one[0].trials[0].progress, res[0].trials[0].progress);
}

TEST(SingleTrialsTest, MalformedResultsAndSpecsAreRefused) {
  tasks::SingleResult r;
  r.agent = 1;
  r.track = 0;
  r.trials.push_back({});
  const std::string good = tasks::EncodeSingleResult(r);
  EXPECT_EQ(tasks::EncodeSingleResult(tasks::DecodeSingleResult(good)), good);
  EXPECT_THROW(tasks::DecodeSingleResult("{"), Error);
  EXPECT_THROW(tasks::DecodeSingleResult(R"({"agent":0,"track":0})"), Error);
  json bad = json::parse(good);
  bad["trials"][0]["race_time_s"] = "x";
  EXPECT_THROW(tasks::DecodeSingleResult(bad.dump()), Error);
  bad = json::parse(good);
  bad["trials"][0]["success"] = true;  // a success without a time
  EXPECT_THROW(tasks::DecodeSingleResult(bad.dump()), Error);
  const jobs::AssetLocator assets(jobs::TrackAssets(testing::TracksDir() / "Spielberg"));
  const jobs::JobEnvironment env{testing::TestLutPath(), false};
  EXPECT_THROW(jobs::MakeJobContext(tasks::kKindSingleTrials, R"({"tracks":["track/Spielberg"],"trials":1,"laps":2,"seed":1,
    "agents":[{"name":"x","kind":"lattice","theta":[0.1,5,5,5,5,5,5,5]}]})", assets, env), Error);  // gamma out of its box
  EXPECT_THROW(jobs::MakeJobContext(tasks::kKindSingleTrials, R"({"tracks":["track/Spielberg"],"trials":1,"laps":2,"seed":1,
    "agents":[{"name":"x","kind":"rocket"}]})", assets, env), Error);
  EXPECT_THROW(jobs::MakeJobContext(tasks::kKindSingleTrials, R"({"tracks":["track/Spielberg"],"trials":0,"laps":2,"seed":1,
    "agents":[{"name":"x","kind":"frenet"}]})", assets, env), Error);
}

TEST(SingleStageTest, FillsTable1FromItsTrialsAndKeepsItsPolicies) {
  const fs::path d = testing::MakeTempDir("single-stage");
  const config::RunConfig c = config::ParseConfig(
      "run: {seed: 5, track: Spielberg}\n"
      "synthesize: {generations: 1, population: 12, scenarios: 2, segment_s: 3.0, dpp_size: 2, eval_dpp_size: 2,"
      " d_near: 3.0}\n"
      "race: {tracks: [Spielberg, Oschersleben]}\n"
      "single: {trials: 2, laps: 2, egos: 2, ppo_steps: 7000, ppo_modes: 'discrete,continuous'}\n",
      "tiny");
  PrepareRunDir(c, d);
  StageContext s;
  s.run_dir = d;
  s.deploy_dir = testing::TracksDir().parent_path();
  s.lut_path = testing::TestLutPath();
  s.progress = false;
  ASSERT_TRUE(RunSynthesis(With(c, s)).finished);
  StageContext o;
  o.run_dir = d;
  o.deploy_dir = s.deploy_dir;
  o.lut_path = s.lut_path;
  o.progress = false;
  const json r = RunSingleStage(With(c, o));
  ASSERT_EQ(r["rows"].size(), 4u);  // lattice (2 egos pooled), PPO x 2, Frenet
  EXPECT_TRUE(r["markdown"].get<std::string>().find("Table 1") != std::string::npos);
  // trials.csv: (2 + 2 + 1) agents x 2 tracks x 2 trials; the cells recomputed from it.
  std::istringstream csv(Bytes(d / "single" / "trials.csv"));
  std::string line;
  std::getline(csv, line);
  std::map<std::pair<std::string, std::string>, std::pair<int, int>> count;  // (kind, track) -> (trials, successes)
  int rows = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) f.push_back(cell);
    ASSERT_EQ(f.size(), 13u);
    auto& c2 = count[{f[1] == "ppo" ? f[0] : f[1], f[2]}];
    ++c2.first;
    c2.second += f[4] == "1";
    ++rows;
  }
  EXPECT_EQ(rows, 5 * 2 * 2);
  const char* keys[4] = {"lattice", "PPO (discrete)", "PPO (continuous)", "frenet"};
  for (int ri = 0; ri < 4; ++ri) {
    for (int t = 0; t < 2; ++t) {
      const json& cell = r["rows"][ri]["per_track"][t];
      const auto& want = count[{keys[ri], cell["track"].get<std::string>()}];
      EXPECT_EQ(cell["trials"].get<int>(), want.first) << keys[ri];
      EXPECT_EQ(cell["successes"].get<int>(), want.second) << keys[ri];
    }
  }
  EXPECT_EQ(r["rows"][0]["per_track"][0]["per_agent"].size(), 2u);
  EXPECT_TRUE(fs::exists(d / "figures" / "single_table1.png"));
  // A rerun trains no PPO (the same spec): the policies' bytes and the table are unchanged.
  const std::string policy = Bytes(d / "single" / "ppo_discrete" / "policy.gtospol");
  const std::string table = Bytes(d / "single" / "trials.csv");
  o.workers = 1;
  const json again = RunSingleStage(With(c, o));
  EXPECT_EQ(Bytes(d / "single" / "ppo_discrete" / "policy.gtospol"), policy);
  EXPECT_EQ(Bytes(d / "single" / "trials.csv"), table);
  EXPECT_EQ(again["rows"], r["rows"]);
}

}  // namespace
}  // namespace gtos::coord
