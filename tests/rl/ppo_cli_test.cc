// The programs as a user runs them: `gtos-trainer ppo` writes the policy, summary, curve and
// CSVs; `gtos-trainer ppo-eval` and `gtos sim --policy` drive the policy; bad flags and damaged
// policy files give one-line errors naming the flag or file.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "common/rl/policy_file.h"
#include "tests/support/test_paths.h"

namespace gtos::rl {
namespace {

namespace fs = std::filesystem;

struct Cli {
  int status = -1;
  std::string out, err;
};

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

Cli RunCli(const std::string& bin, const std::string& args, const fs::path& scratch) {
  const fs::path out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  const std::string cmd = bin + " " + args + " > " + out.string() + " 2> " + err.string();
  const int rc = std::system(cmd.c_str());
  Cli c;
  c.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  c.out = ReadText(out);
  c.err = ReadText(err);
  return c;
}

const std::string kTrainer = GTOS_TRAINER_BIN;
const std::string kSpielberg = GTOS_DEPLOY_DIR "/tracks/Spielberg";

TEST(PpoCli, CartPoleWritesPolicySummaryCurveAndCsvs) {
  const fs::path dir = testing::MakeTempDir("ppo_cli_cartpole");
  const Cli c = RunCli(kTrainer, "ppo --env cartpole --steps 20480 --seed 3 --out " + (dir / "out").string(), dir);
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_NE(c.err.find("100% 20480/20480 steps"), std::string::npos) << c.err;  // the progress bar
  EXPECT_NE(c.err.find("gtos-trainer ppo: 20480 steps"), std::string::npos) << c.err;
  const nlohmann::json s = nlohmann::json::parse(ReadText(dir / "out" / "summary.json"));
  EXPECT_EQ(s["steps"], 20480);
  EXPECT_EQ(s["iterations"], 40);
  EXPECT_EQ(s["config"]["seed"], 3);
  EXPECT_EQ(s["config"]["num_envs"], 4);
  EXPECT_GT(s["steps_per_s"].get<double>(), 1000.0);
  EXPECT_GT(s["return_mean_last20"].get<double>(), 30.0);  // random play is ~22 per episode
  const PolicyModel p = LoadPolicy(dir / "out" / "policy.gtospol");
  EXPECT_EQ(p.shape.obs_dim, 4);
  EXPECT_EQ(p.shape.head, 2);
  EXPECT_EQ(p.env["env"], "cartpole");
  EXPECT_GT(fs::file_size(dir / "out" / "returns.png"), 5000u);
  const std::string episodes = ReadText(dir / "out" / "episodes.csv");
  EXPECT_EQ(episodes.rfind("global_step,return,length,env\n", 0), 0u);
  EXPECT_NE(ReadText(dir / "out" / "iterations.csv").find("\n40,20480,"), std::string::npos);
}

TEST(PpoCli, BadFlagsGiveOneLineNamingTheFlag) {
  const fs::path dir = testing::MakeTempDir("ppo_cli_bad");
  Cli c = RunCli(kTrainer, "ppo --env cartpole --minibatches 3 --out " + (dir / "o").string(), dir);
  EXPECT_EQ(c.status, 1);
  EXPECT_EQ(c.err, "gtos-trainer ppo: error: ppo: --minibatches 3 must divide the batch of 512 steps (--envs x --env-steps)\n");
  c = RunCli(kTrainer, "ppo --mode discrete --out " + (dir / "o").string(), dir);
  EXPECT_EQ(c.status, 1);
  EXPECT_NE(c.err.find("--track is required"), std::string::npos) << c.err;
  c = RunCli(kTrainer, "ppo --env cartpole --steps 100 --out " + (dir / "o").string(), dir);
  EXPECT_NE(c.err.find("--steps 100 is less than one batch"), std::string::npos) << c.err;
  // The regret trainer's flags are unchanged.
  c = RunCli(kTrainer, "--out x", dir);
  EXPECT_EQ(c.status, 2);
  EXPECT_NE(c.err.find("--dataset and --out are required"), std::string::npos) << c.err;
}

// One racing iteration (7 envs x 1000 steps, discrete), then the trials and `gtos sim --policy`.
TEST(PpoCli, RacingPolicyIsEvaluatedAndDrivenBySim) {
  const fs::path dir = testing::MakeTempDir("ppo_cli_racing");
  const fs::path out = dir / "out";
  Cli c = RunCli(kTrainer, "ppo --track " + kSpielberg + " --mode discrete --steps 7000 --quiet --eval-track " + kSpielberg +
                            " --trials 2 --out " + out.string(),
              dir);
  ASSERT_EQ(c.status, 0) << c.err;
  const nlohmann::json s = nlohmann::json::parse(ReadText(out / "summary.json"));
  EXPECT_EQ(s["track"], "Spielberg");
  EXPECT_EQ(s["env_config"]["beams"], 84);
  EXPECT_EQ(s["evaluation"]["Spielberg"]["trials"], 2);
  EXPECT_EQ(s["evaluation"]["Spielberg"]["per_trial"].size(), 2u);
  const fs::path policy = out / "policy.gtospol";
  c = RunCli(kTrainer, "ppo-eval --policy " + policy.string() + " --eval-track " + kSpielberg + " --trials 2", dir);
  ASSERT_EQ(c.status, 0) << c.err;
  const nlohmann::json e = nlohmann::json::parse(c.out);
  // The same trials as after training (same seed, same policy).
  EXPECT_EQ(e["Spielberg"]["per_trial"], s["evaluation"]["Spielberg"]["per_trial"]);
#ifdef GTOS_BIN
  c = RunCli(GTOS_BIN, "sim --track " + kSpielberg + " --policy " + policy.string() + " --json --laps 1", dir);
  EXPECT_TRUE(c.status == 0 || c.status == 3) << c.err;
  const nlohmann::json j = nlohmann::json::parse(c.out);
  EXPECT_EQ(j["track"], "Spielberg");
  EXPECT_EQ(j["driver"], "ppo discrete");
  EXPECT_EQ(j["laps_requested"], 1);
  EXPECT_TRUE(j.contains("laps_completed") && j.contains("lap_times_s") && j.contains("collision"));
  EXPECT_EQ(c.status == 0, j["laps_completed"] == 1 && j["collision"] == false);
  // A damaged policy: one line naming the file.
  const fs::path bad = dir / "bad.gtospol";
  std::string bytes = ReadText(policy);
  bytes[bytes.size() - 3] ^= 1;
  std::ofstream(bad, std::ios::binary) << bytes;
  c = RunCli(GTOS_BIN, "sim --track " + kSpielberg + " --policy " + bad.string(), dir);
  EXPECT_EQ(c.status, 1);
  EXPECT_EQ(c.err, "gtos: error: " + bad.string() + ": corrupt policy file (payload SHA-256 mismatch)\n");
#endif
}

}  // namespace
}  // namespace gtos::rl
