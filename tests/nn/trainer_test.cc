// gtos-trainer: the strict train config, the dataset reader's checks, the split by tree, the
// argmax metrics and baselines by hand, and the executable end to end on a small synthetic
// dataset written by gtos::game::RegretDataset (good run, and bad inputs that leave nothing).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

#include "common/core/csv.h"
#include "common/core/error.h"
#include "common/core/random.h"
#include "common/game/dataset.h"
#include "common/game/synthetic_simulator.h"
#include "common/io/atomic_file.h"
#include "common/io/npy.h"
#include "common/io/sha256.h"
#include "common/nn/model_file.h"
#include "tests/support/test_paths.h"
#include "common/config/run_config.h"
#include "common/config/train_config.h"
#include "common/regret/metrics.h"
#include "common/regret/regret_data.h"

namespace gtos::regret {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using config::ConfigHash;
using config::LoadTrainConfig;
using config::ParseTrainConfig;
using config::ToYaml;
using config::TrainConfig;

// ---------------------------------------------------------------------------------------------
// Config

TEST(TrainConfigTest, DefaultsAreThePapersAndRoundTripCanonically) {
  const TrainConfig c;
  EXPECT_EQ(c.hidden, std::vector<int>{2048});
  EXPECT_EQ(c.activation, "leaky_relu");
  EXPECT_EQ(c.loss, "l1");
  EXPECT_EQ(c.lr, 0.005);
  EXPECT_EQ(c.batch_size, 1024);
  EXPECT_EQ(c.epochs, 2000);
  EXPECT_EQ(c.plateau_patience, 10);
  EXPECT_EQ(c.plateau_factor, 0.1);
  EXPECT_EQ(c.plateau_threshold, 1e-4);
  EXPECT_EQ(c.Spec(40).sizes, (std::vector<int>{40, 2048, 1}));
  EXPECT_EQ(ParseTrainConfig("", "empty"), c);
  TrainConfig d;
  d.hidden = {64, 32};
  d.lr = 0.1 + 0.2;  // not exactly representable as typed
  d.restore_best = false;
  d.seed = 12345678901234ull;
  EXPECT_EQ(ParseTrainConfig(ToYaml(d), "canonical"), d);
  EXPECT_NE(ConfigHash(d), ConfigHash(c));
  // A run config's train section: the run config reader hands it over (and checks the rest);
  // the train reader alone takes only a train section.
  const std::string run_config = "run: {seed: 3}\nenumerate: {segments: 3}\ntrain: {epochs: 7, hidden: [16]}\n";
  const TrainConfig e = config::ParseConfig(run_config, "p").Get<TrainConfig>();
  EXPECT_EQ(e.epochs, 7);
  EXPECT_EQ(e.hidden, std::vector<int>{16});
  EXPECT_THROW(ParseTrainConfig(run_config, "p"), Error);
}

std::string ConfigError(const std::string& yaml) {
  try {
    ParseTrainConfig(yaml, "cfg.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(TrainConfigTest, StrictKeysTypesAndRanges) {
  EXPECT_NE(ConfigError("train: {epoch: 5}").find("cfg.yaml: train.epoch: unknown key (known: seed, hidden"),
            std::string::npos);
  EXPECT_NE(ConfigError("trian: {epochs: 5}").find("cfg.yaml: unknown section 'trian'"), std::string::npos);
  EXPECT_NE(ConfigError("train: {epochs: five}").find("cfg.yaml: train.epochs: expected an integer"), std::string::npos);
  EXPECT_NE(ConfigError("train: {lr: -1}").find("cfg.yaml: train.lr = -1 is outside"), std::string::npos);
  EXPECT_NE(ConfigError("train: {hidden: 2048}").find("train.hidden: expected a list of integers"), std::string::npos);
  EXPECT_NE(ConfigError("train: {hidden: [0]}").find("train.hidden = 0 is outside [1, 65536]"), std::string::npos);
  EXPECT_EQ(ParseTrainConfig("train: {hidden: []}", "linear").Spec(40).sizes, (std::vector<int>{40, 1}));
  EXPECT_NE(ConfigError("train: {activation: sigmoid}").find("cfg.yaml: train.activation: unknown activation 'sigmoid'"),
            std::string::npos);
  EXPECT_NE(ConfigError("train: {restore_best: maybe}").find("expected true or false"), std::string::npos);
  EXPECT_NE(ConfigError("train: [1, 2]").find("'train' must be a mapping"), std::string::npos);
  EXPECT_NE(ConfigError("train: {epochs: [").find("malformed YAML"), std::string::npos);
}

TEST(TrainConfigTest, AdditionsDefaultToThePapersBehaviourAndAreChecked) {
  const TrainConfig c;
  EXPECT_EQ(c.weight_decay, 0.0);
  EXPECT_EQ(c.target_center, "none");
  EXPECT_EQ(c.target_baseline, "none");
  EXPECT_EQ(c.select_fraction, 0.0);
  EXPECT_EQ(c.select_by, "loss");
  EXPECT_EQ(c.Options(1).adam.weight_decay, 0.0);
  const TrainConfig d = ParseTrainConfig(
      "train: {weight_decay: 0.01, target_center: infoset, target_baseline: action_mean, select_fraction: 0.25, "
      "select_by: regret_given_up}",
      "d");
  EXPECT_EQ(d.Options(1).adam.weight_decay, 0.01);
  EXPECT_EQ(ParseTrainConfig(ToYaml(d), "canonical"), d);
  for (const TrainConfig& e : {ParseTrainConfig("train: {weight_decay: 0.01}", "e"),
                               ParseTrainConfig("train: {target_center: infoset}", "e"),
                               ParseTrainConfig("train: {target_baseline: action_mean}", "e"),
                               ParseTrainConfig("train: {select_fraction: 0.2}", "e")}) {
    EXPECT_NE(ConfigHash(e), ConfigHash(c));  // each is part of the model's train config hash
  }
  EXPECT_NE(ConfigError("train: {weight_decay: -1}").find("cfg.yaml: train.weight_decay = -1 is outside"),
            std::string::npos);
  EXPECT_NE(ConfigError("train: {target_center: tree}").find("cfg.yaml: train.target_center: unknown value 'tree' (known: none, infoset)"),
            std::string::npos);
  EXPECT_NE(ConfigError("train: {target_baseline: median}").find("train.target_baseline: unknown value 'median'"),
            std::string::npos);
  EXPECT_NE(ConfigError("train: {select_fraction: 0.95}").find("train.select_fraction = 0.94999999999999996 is outside [0, 0.9"),
            std::string::npos);
  EXPECT_NE(ConfigError("train: {select_by: l1}").find("train.select_by: unknown value 'l1'"), std::string::npos);
  // Choosing the epoch by argmax on the trees it is reported on would report a chosen score.
  EXPECT_NE(ConfigError("train: {select_by: agreement}").find("train.select_by: 'agreement' needs select_fraction > 0"),
            std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Metrics by hand

RegretData HandData() {
  // Tree 0, player 0, infoset 0: targets (0.1, 0.5, 0.2, −1) → best action 1.
  // Tree 0, player 1, infoset 1: (0, 0, −0.3, −0.3) → actions 0 and 1 tie.
  // Tree 1, player 0, infoset 0: (−0.2, −0.1, 0.4, 0) → best action 2.
  RegretData d;
  d.rows = 12;
  d.y64 = {0.1, 0.5, 0.2, -1, 0, 0, -0.3, -0.3, -0.2, -0.1, 0.4, 0};
  for (int r = 0; r < 12; ++r) {
    const int g = r / 4;
    d.meta.insert(d.meta.end(), {g == 2 ? 1 : 0, g == 1 ? 1 : 0, 0, g == 1 ? 1 : 0, r % 4, 0});
  }
  return d;
}

TEST(MetricsTest, ArgmaxAgreementAndRegretGivenUpByHand) {
  const RegretData d = HandData();
  std::vector<int> all(12);
  for (int r = 0; r < 12; ++r) all[static_cast<std::size_t>(r)] = r;
  const std::vector<InfosetRows> g = GroupByInfoset(d, all);
  ASSERT_EQ(g.size(), 3u);
  // Predictions choose action 1, 1 (a tie with the best: agreement), 0 (gives up 0.6).
  const std::vector<double> score = {0, 9, 0, 0, 0, 9, 0, 0, 9, 0, 0, 0};
  const ArgmaxStats s = EvaluateArgmax(d, g, score);
  EXPECT_EQ(s.infosets, 3);
  EXPECT_EQ(s.differs, 1);
  EXPECT_DOUBLE_EQ(s.agreement, 2.0 / 3.0);
  EXPECT_NEAR(s.given_up_when_differs, 0.6, 1e-15);
  EXPECT_NEAR(s.given_up_mean, 0.2, 1e-15);
  // Uniformly random: agreement = mean(1/4, 2/4, 1/4); given up = mean over actions of the gap:
  // infoset 0: (0.4 + 0 + 0.3 + 1.5)/4 = 0.55; 1: (0.3 + 0.3)/4 = 0.15; 2: (0.6 + 0.5 + 0.4)/4 = 0.375.
  const ArgmaxStats u = UniformRandomArgmax(d, g);
  EXPECT_DOUBLE_EQ(u.agreement, (0.25 + 0.5 + 0.25) / 3);
  EXPECT_NEAR(u.given_up_mean, (0.55 + 0.15 + 0.375) / 3, 1e-15);
  // Conditional on differing: total expected gap / expected disagreements (3/4 + 2/4 + 3/4).
  EXPECT_NEAR(u.given_up_when_differs, (0.55 + 0.15 + 0.375) / 2.0, 1e-15);
  EXPECT_EQ(u.differs, 2);
  // Constant baseline: per-action means over rows (0.1+0−0.2)/3, (0.5+0−0.1)/3, ...
  const std::vector<double> m = MeanTargetPerAction(d, all);
  ASSERT_EQ(m.size(), 4u);
  EXPECT_NEAR(m[1], 0.4 / 3, 1e-15);
  EXPECT_NEAR(m[3], -1.3 / 3, 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Synthetic datasets on disk

// A dataset of `trees` trees of the m = 3, k = 2 game (31 features, like the quick preset) on
// the analytic simulator, each from its own starting V pair, written into run/dataset.
fs::path WriteSyntheticRun(const std::string& tag, int trees) {
  const fs::path run = testing::MakeTempDir(tag);
  game::ObjectiveGameConfig c;
  c.num_segments = 3;
  c.num_objectives = 2;
  c.horizon_s = 6.0;
  game::SolveOptions so;
  so.cfr = game::CfrOptions::Plus();
  so.target_nash_conv = 1e-3;
  game::RegretDataset d(c, game::FeatureKind::kRaceGap);
  Rng rng(42);
  for (int t = 0; t < trees; ++t) {
    game::SyntheticSimulatorParams p;
    p.collision_threshold = 3.0;
    game::SyntheticSegmentSimulator sim(p);
    game::ObjectivePoint e0, o0;
    e0.v = {rng.Uniform(-2, 2), rng.Uniform(0, 2), 0, 0};
    o0.v = {rng.Uniform(-2, 2), rng.Uniform(0, 2), 0, 0};
    const game::ObjectiveGame g = game::BuildObjectiveGame(game::EnumerateTree(sim, sim.Start(), e0, o0, c));
    d.AddTree(t, g, game::SolveObjectiveGame(g, so), 0);
  }
  fs::create_directories(run / "dataset");
  d.Write(run / "dataset", "synthetic");
  return run;
}

std::string LoadError(const fs::path& dir) {
  try {
    LoadRegretData(dir);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Rewrites one array with its sidecar entry updated, so that the hash check passes and the
// content check is what refuses it.
void ReplaceArray(const fs::path& ds, const char* key, const char* file, std::span<const float> v, std::size_t rows,
                  std::size_t cols) {
  json side = json::parse(ReadFileText(ds / "regret_dataset.json"));
  side["files"][key]["sha256"] = io::WriteNpy(ds / file, v, rows, cols);
  side["files"][key]["shape"] = {rows, cols};
  io::WriteJsonAtomic(ds / "regret_dataset.json", side);
}

TEST(RegretDataTest, ReadsAVerifiedDatasetAndSplitsByTree) {
  const fs::path run = WriteSyntheticRun("trainer_data", 10);
  const RegretData d = LoadRegretData(run);
  EXPECT_EQ(d.features, 31);
  EXPECT_EQ(d.feature_names.size(), 31u);
  EXPECT_EQ(d.feature_names[0], "self_v[0][0]");
  EXPECT_GT(d.rows, 10 * 4);
  EXPECT_EQ(d.config_hash, "synthetic");
  EXPECT_EQ(LoadRegretData(run / "dataset").rows, d.rows);  // the folder itself works too
  const TreeSplit s = SplitByTree(d, 0.2, 1);
  EXPECT_EQ(s.val_trees.size(), 2u);
  EXPECT_EQ(s.train_trees.size(), 8u);
  EXPECT_EQ(s.train_rows.size() + s.val_rows.size(), static_cast<std::size_t>(d.rows));
  for (int r : s.val_rows) {
    EXPECT_TRUE(std::find(s.val_trees.begin(), s.val_trees.end(), d.tree(r)) != s.val_trees.end());
  }
  const TreeSplit again = SplitByTree(d, 0.2, 1);
  EXPECT_EQ(again.val_trees, s.val_trees);
  EXPECT_EQ(again.val_rows, s.val_rows);
  bool differs = false;
  for (std::uint64_t seed = 2; seed < 6; ++seed) differs = differs || SplitByTree(d, 0.2, seed).val_trees != s.val_trees;
  EXPECT_TRUE(differs);
}

TEST(RegretDataTest, RefusesMissingChangedMisshapenAndNonFiniteData) {
  EXPECT_NE(LoadError(testing::MakeTempDir("trainer_none")).find("regret_dataset.json: not found"), std::string::npos);
  const fs::path run = WriteSyntheticRun("trainer_bad", 3);
  const fs::path ds = run / "dataset";
  const RegretData d = LoadRegretData(run);
  {  // A changed byte: the SHA-256 no longer matches the sidecar.
    std::string bytes = ReadFileText(ds / "regret_targets.npy");
    bytes.back() = static_cast<char>(bytes.back() ^ 1);
    io::WriteFileAtomic(ds / "regret_targets.npy", bytes);
    EXPECT_NE(LoadError(run).find("regret_targets.npy: SHA-256 differs from"), std::string::npos) << LoadError(run);
    ReplaceArray(ds, "targets", "regret_targets.npy", d.y, static_cast<std::size_t>(d.rows), 1);
    EXPECT_EQ(LoadError(run), "");
  }
  {  // 30 feature columns for 31 names.
    std::vector<float> x30;
    for (int r = 0; r < d.rows; ++r) x30.insert(x30.end(), d.x.begin() + r * 31, d.x.begin() + r * 31 + 30);
    ReplaceArray(ds, "features", "regret_features.npy", x30, static_cast<std::size_t>(d.rows), 30);
    EXPECT_NE(LoadError(run).find("regret_features.npy: 30 columns, expected 31"), std::string::npos) << LoadError(run);
  }
  {  // A NaN feature.
    std::vector<float> x = d.x;
    x[5 * 31 + 3] = std::numeric_limits<float>::quiet_NaN();
    ReplaceArray(ds, "features", "regret_features.npy", x, static_cast<std::size_t>(d.rows), 31);
    EXPECT_NE(LoadError(run).find("regret_features.npy: non-finite value at row 5, column 3"), std::string::npos)
        << LoadError(run);
  }
}

// ---------------------------------------------------------------------------------------------
// The executable

struct Cli {
  int status = -1;
  std::string out, err;
};

Cli RunTrainerCli(const std::string& args, const fs::path& scratch) {
  const fs::path out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  const std::string cmd = std::string(GTOS_TRAINER_BIN) + " " + args + " > " + out.string() + " 2> " + err.string();
  const int rc = std::system(cmd.c_str());
  Cli c;
  c.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  c.out = ReadFileText(out);
  c.err = ReadFileText(err);
  return c;
}

TEST(TrainerCliTest, TrainsWritesModelCurveConfigAndMetrics) {
  const fs::path run = WriteSyntheticRun("trainer_cli", 8);
  const fs::path scratch = testing::MakeTempDir("trainer_cli_io");
  const fs::path cfg = scratch / "train.yaml";
  std::ofstream(cfg) << "train:\n  hidden: [64]\n  batch_size: 32\n  lr: 0.003\n";
  const Cli c = RunTrainerCli("--dataset " + run.string() + " --out " + run.string() + " --config " + cfg.string() +
                                  " --epochs 15 --seed 4 --threads 2 --json",
                              scratch);
  ASSERT_EQ(c.status, 0) << c.err;
  // One progress line per epoch on stderr, then the summary.
  EXPECT_NE(c.err.find("train: epoch 1/15  train L1 "), std::string::npos);
  EXPECT_NE(c.err.find("train: epoch 15/15"), std::string::npos);
  EXPECT_NE(c.err.find("argmax agreement"), std::string::npos);
  const json m = json::parse(c.out);
  EXPECT_EQ(m["training"]["epochs_run"], 15);
  EXPECT_EQ(m["split"]["val_trees"].size(), 2u);  // round(0.2 · 8)
  for (const char* k : {"argmax_agreement", "regret_given_up_mean_m", "regret_given_up_when_differs_m", "l1_m"}) {
    EXPECT_TRUE(m["validation"][k].is_number()) << k;
  }
  EXPECT_TRUE(m["baselines"]["constant_per_action"]["argmax_agreement"].is_number());
  EXPECT_TRUE(m["baselines"]["uniform_random"]["argmax_agreement"].is_number());
  // The files, and the sidecar on disk is what was printed.
  const fs::path model = run / "model";
  EXPECT_EQ(json::parse(ReadFileText(model / "regret_mlp.json")), m);
  EXPECT_TRUE(fs::is_regular_file(run / "figures" / "training_curve.png"));
  EXPECT_EQ(ReadFileText(model / "history.csv").substr(0, 37), "epoch,train_loss,val_loss,lr,seconds\n");
  const TrainConfig eff = LoadTrainConfig(model / "train_config.yaml");
  EXPECT_EQ(eff.epochs, 15);  // overrides are recorded
  EXPECT_EQ(eff.seed, 4u);
  EXPECT_EQ(eff.hidden, std::vector<int>{64});
  // The model loads against the dataset's feature layout and carries the config hash.
  const RegretData d = LoadRegretData(run);
  const nn::MlpModel mm = nn::LoadModel(model / "regret_mlp.gtosnn", nn::FeatureLayoutHash(d.feature_names));
  EXPECT_EQ(mm.spec.sizes, (std::vector<int>{31, 64, 1}));
  EXPECT_EQ(mm.train_config_hash, ConfigHash(eff));
  EXPECT_EQ(m["model"]["sha256"], io::Sha256File(model / "regret_mlp.gtosnn"));
  // Same command again: bitwise the same model (same seed, same slices; threads 1 this time).
  const fs::path run2 = scratch / "again";
  const Cli c2 = RunTrainerCli("--dataset " + run.string() + " --out " + run2.string() + " --config " + cfg.string() +
                                   " --epochs 15 --seed 4 --threads 1 --quiet",
                               scratch);
  ASSERT_EQ(c2.status, 0) << c2.err;
  EXPECT_EQ(c2.err.find("train: epoch"), std::string::npos);  // --quiet
  EXPECT_EQ(io::Sha256File(run2 / "model" / "regret_mlp.gtosnn"), io::Sha256File(model / "regret_mlp.gtosnn"));
}

// Where the regret's argmax depends on the features (the analytic synthetic game: a segment's
// outcome is a smooth function of both V's), the paper's network with the quick budget picks
// it far more often than the constant-per-action and the random predictors, on held-out trees.
// (On the quick racing preset the margin is smaller and is measured, not asserted: README.)
TEST(TrainerCliTest, BeatsTheConstantAndRandomWhereTheFeaturesCarryTheArgmax) {
  const fs::path run = WriteSyntheticRun("trainer_learns", 25);
  const fs::path scratch = testing::MakeTempDir("trainer_learns_io");
  const fs::path cfg = scratch / "train.yaml";
  std::ofstream(cfg) << "train:\n  epochs: 300\n  early_stop_patience: 50\n";
  for (int seed : {1, 2}) {
    const Cli c = RunTrainerCli("--dataset " + run.string() + " --out " + (scratch / std::to_string(seed)).string() +
                                    " --config " + cfg.string() + " --seed " + std::to_string(seed) + " --json --quiet",
                                scratch);
    ASSERT_EQ(c.status, 0) << c.err;
    const json m = json::parse(c.out);
    const double mlp = m["validation"]["argmax_agreement"].get<double>();
    const double constant = m["baselines"]["constant_per_action"]["argmax_agreement"].get<double>();
    const double random = m["baselines"]["uniform_random"]["argmax_agreement"].get<double>();
    EXPECT_GT(mlp, constant + 0.15) << "seed " << seed;
    EXPECT_GT(mlp, random + 0.15) << "seed " << seed;
    EXPECT_LT(m["validation"]["regret_given_up_mean_m"].get<double>(),
              m["baselines"]["constant_per_action"]["regret_given_up_mean_m"].get<double>())
        << "seed " << seed;
  }
}

TEST(TrainerCliTest, ResidualOverTheActionMeanWithAnInnerSelectionSplit) {
  const fs::path run = WriteSyntheticRun("trainer_res", 8);
  const fs::path scratch = testing::MakeTempDir("trainer_res_io");
  const fs::path cfg = scratch / "train.yaml";
  std::ofstream(cfg) << "train:\n  hidden: [16]\n  batch_size: 32\n  lr: 0.003\n  weight_decay: 0.01\n"
                        "  target_baseline: action_mean\n  select_fraction: 0.25\n  select_by: regret_given_up\n";
  const Cli c = RunTrainerCli("--dataset " + run.string() + " --out " + run.string() + " --config " + cfg.string() +
                                  " --epochs 6 --seed 2 --threads 2 --json --quiet",
                              scratch);
  ASSERT_EQ(c.status, 0) << c.err;
  const json m = json::parse(c.out);
  // The offsets are the constant predictor's per-action means (same rows, same order: bitwise).
  const std::vector<double> offset = m["training"]["action_offset_m"];
  const std::vector<double> constant = m["baselines"]["constant_per_action"]["per_action_mean_m"];
  EXPECT_EQ(offset, constant);
  ASSERT_FALSE(offset.empty());
  // The inner trees are training trees (round(0.25 · 6) = 2 of them), never held-out ones.
  const std::vector<int> sel = m["training"]["select_trees"], val = m["split"]["val_trees"],
                         train = m["split"]["train_trees"];
  EXPECT_EQ(sel.size(), 2u);
  for (int t : sel) {
    EXPECT_NE(std::find(train.begin(), train.end(), t), train.end()) << t;
    EXPECT_EQ(std::find(val.begin(), val.end(), t), val.end()) << t;
  }
  // The model file carries the offsets on the one-hot action columns: self-contained inference.
  const RegretData d = LoadRegretData(run);
  const nn::MlpModel mm = nn::LoadModel(run / "model" / "regret_mlp.gtosnn", nn::FeatureLayoutHash(d.feature_names));
  ASSERT_EQ(mm.output_offset.size(), d.features);
  for (std::size_t a = 0; a < offset.size(); ++a) {
    const auto it = std::find(d.feature_names.begin(), d.feature_names.end(), "action[" + std::to_string(a) + "]");
    ASSERT_NE(it, d.feature_names.end());
    EXPECT_EQ(mm.output_offset[it - d.feature_names.begin()], static_cast<float>(offset[a]));
  }
  for (int j = 0; j < d.features; ++j) {  // and nothing elsewhere
    if (d.feature_names[static_cast<std::size_t>(j)].rfind("action[", 0) != 0) {
      EXPECT_EQ(mm.output_offset[j], 0.0f) << j;
    }
  }
  // Bitwise the same model with one thread.
  const fs::path run2 = scratch / "again";
  ASSERT_EQ(RunTrainerCli("--dataset " + run.string() + " --out " + run2.string() + " --config " + cfg.string() +
                              " --epochs 6 --seed 2 --threads 1 --quiet",
                          scratch)
                .status,
            0);
  EXPECT_EQ(io::Sha256File(run2 / "model" / "regret_mlp.gtosnn"), io::Sha256File(run / "model" / "regret_mlp.gtosnn"));
}

TEST(TrainerCliTest, BadInputIsOneLineNonZeroAndWritesNothing) {
  const fs::path scratch = testing::MakeTempDir("trainer_cli_bad");
  const fs::path run = WriteSyntheticRun("trainer_cli_bad_run", 3);
  const fs::path out = scratch / "out";
  auto expect_refused = [&](const std::string& args, const std::string& what) {
    const Cli c = RunTrainerCli(args + " --out " + out.string(), scratch);
    EXPECT_EQ(c.status, 1) << args << ": " << c.err;
    EXPECT_NE(c.err.find("gtos-trainer: error: "), std::string::npos) << c.err;
    EXPECT_NE(c.err.find(what), std::string::npos) << c.err;
    EXPECT_EQ(std::count(c.err.begin(), c.err.end(), '\n'), 1) << c.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  };
  expect_refused("--dataset " + (scratch / "nowhere").string(), "regret_dataset.json: not found");
  const fs::path cfg = scratch / "bad.yaml";
  std::ofstream(cfg) << "train: {epoch: 3}\n";
  expect_refused("--dataset " + run.string() + " --config " + cfg.string(), "train.epoch: unknown key");
  // A feature file changed after the sidecar was written.
  std::string bytes = ReadFileText(run / "dataset" / "regret_features.npy");
  bytes[bytes.size() - 1] = static_cast<char>(bytes.back() ^ 4);
  io::WriteFileAtomic(run / "dataset" / "regret_features.npy", bytes);
  expect_refused("--dataset " + run.string(), "SHA-256 differs");
  // CLI11 itself: a missing required option.
  const Cli help = RunTrainerCli("--help", scratch);
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("--dataset"), std::string::npos);
  EXPECT_NE(RunTrainerCli("--out " + out.string(), scratch).status, 0);
}

}  // namespace
}  // namespace gtos::regret
