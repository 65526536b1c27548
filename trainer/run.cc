#include "trainer/run.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "common/core/error.h"
#include "common/io/atomic_file.h"
#include "common/io/sha256.h"
#include "common/nn/model_file.h"
#include "common/nn/standardizer.h"
#include "common/nn/train.h"
#include "common/viz/plot.h"
#include "trainer/config.h"
#include "trainer/metrics.h"
#include "trainer/regret_data.h"

namespace gtos::trainer {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

nn::Samples MakeSamples(const RegretData& d, const nn::Standardizer& st, const std::vector<int>& rows) {
  nn::Samples s;
  s.x.resize(d.features, static_cast<Eigen::Index>(rows.size()));
  s.y.resize(1, static_cast<Eigen::Index>(rows.size()));
  for (std::size_t j = 0; j < rows.size(); ++j) {
    const auto r = static_cast<std::size_t>(rows[j]);
    const auto c = static_cast<Eigen::Index>(j);
    st.Apply(d.x.data() + r * static_cast<std::size_t>(d.features), s.x.col(c).data());
    s.y(0, c) = d.y[r];
  }
  return s;
}

double MeanAbsError(const RegretData& d, const std::vector<int>& rows, const std::vector<double>& score) {
  double sum = 0;
  for (int r : rows) sum += std::abs(score[static_cast<std::size_t>(r)] - d.y64[static_cast<std::size_t>(r)]);
  return rows.empty() ? 0.0 : sum / static_cast<double>(rows.size());
}

json StatsJson(const ArgmaxStats& s) {
  return json{{"infosets", s.infosets},
              {"argmax_agreement", s.agreement},
              {"differs", s.differs},
              {"regret_given_up_mean_m", s.given_up_mean},
              {"regret_given_up_when_differs_m", s.given_up_when_differs}};
}

void WriteCurve(const fs::path& path, const nn::TrainResult& r, const std::string& loss_name) {
  std::vector<double> ep, tr, va, lr;
  for (const nn::EpochRecord& e : r.history) {
    ep.push_back(e.epoch);
    tr.push_back(std::log10(e.train_loss));
    va.push_back(std::log10(e.val_loss));
    lr.push_back(std::log10(e.lr));
  }
  Plot loss("Regret MLP: " + loss_name + " loss per epoch (validation = held-out trees)", "epoch",
            "log10(" + loss_name + " loss / m" + (loss_name == "L2" ? "^2" : "") + ")");
  loss.Line("train", ep, tr, Rgb{31, 119, 180});
  loss.Line("validation", ep, va, Rgb{214, 39, 40});
  double lo = 1e300, hi = -1e300;
  for (double v : tr) lo = std::min(lo, v), hi = std::max(hi, v);
  for (double v : va) lo = std::min(lo, v), hi = std::max(hi, v);
  // Grey vertical lines where ReduceLROnPlateau lowered the rate.
  bool first = true;
  for (std::size_t i = 1; i < r.history.size(); ++i) {
    if (r.history[i].lr < r.history[i - 1].lr && std::isfinite(lo)) {
      loss.Line(first ? "lr x0.1" : "", {ep[i], ep[i]}, {lo, hi}, Rgb{150, 150, 150});
      first = false;
    }
  }
  if (r.best_epoch > 0) {
    loss.Scatter("best validation", {static_cast<double>(r.best_epoch)}, {std::log10(r.best_val_loss)}, Rgb{0, 0, 0}, 5);
  }
  Plot rate("Learning rate (Adam; ReduceLROnPlateau on the validation loss)", "epoch", "log10(learning rate)");
  rate.Line("lr", ep, lr, Rgb{44, 160, 44});
  SavePlots(path, {loss, rate}, 1, 900, 420);
}

std::string HistoryCsv(const nn::TrainResult& r) {
  std::string out = "epoch,train_loss,val_loss,lr,seconds\n";
  char buf[160];
  for (const nn::EpochRecord& e : r.history) {
    std::snprintf(buf, sizeof(buf), "%d,%.9g,%.9g,%.9g,%.3f\n", e.epoch, e.train_loss, e.val_loss, e.lr, e.seconds);
    out += buf;
  }
  return out;
}

}  // namespace

json RunTrainer(const RunOptions& o) {
  // 1. Read and check everything before writing anything.
  TrainConfig cfg = o.config.empty() ? TrainConfig{} : LoadTrainConfig(o.config);
  if (o.epochs) {
    if (*o.epochs < 1) throw Error("--epochs must be at least 1");
    cfg.epochs = *o.epochs;
  }
  if (o.seed) cfg.seed = *o.seed;
  if (o.threads < 1) throw Error("--threads must be at least 1");
  const RegretData data = LoadRegretData(o.dataset);
  const TreeSplit split = SplitByTree(data, cfg.val_fraction, cfg.seed);
  const nn::MlpSpec spec = cfg.Spec(data.features);
  const nn::TrainOptions topt = cfg.Options(o.threads);
  topt.Validate();
  const std::string config_yaml = ToYaml(cfg);
  const std::string config_hash = io::Sha256Hex(config_yaml);

  // 2. Standardize on the training split and train.
  const nn::Standardizer st = cfg.standardize ? nn::Standardizer::Fit(data.x, data.features, split.train_rows)
                                              : nn::Standardizer::Identity(data.features);
  const nn::Samples train = MakeSamples(data, st, split.train_rows);
  const nn::Samples val = MakeSamples(data, st, split.val_rows);
  nn::Trainer trainer(spec, topt);
  trainer.InitParams();
  const std::string loss_name = cfg.loss == "l1" ? "L1" : "L2";
  nn::TrainResult result = nn::Train(train, val, &trainer, [&](const nn::EpochRecord& e) {
    if (!o.progress) return;
    std::fprintf(stderr, "train: epoch %d/%d  train %s %.5f  val %.5f  lr %.1e  %.1f s%s\n", e.epoch, cfg.epochs,
                 loss_name.c_str(), e.train_loss, e.val_loss, e.lr, e.seconds, e.best ? "  *best" : "");
  });

  // 3. Evaluate: the model, a constant and a random predictor, on the held-out trees.
  std::vector<double> score(static_cast<std::size_t>(data.rows), 0.0);
  for (const auto* part : {&split.train_rows, &split.val_rows}) {
    const nn::Samples& s = part == &split.train_rows ? train : val;
    nn::Matrix<float> pred(1, s.size());
    trainer.Predict(s.x, &pred);
    for (std::size_t j = 0; j < part->size(); ++j) score[static_cast<std::size_t>((*part)[j])] = pred(0, static_cast<Eigen::Index>(j));
  }
  const std::vector<InfosetRows> val_groups = GroupByInfoset(data, split.val_rows);
  const std::vector<InfosetRows> train_groups = GroupByInfoset(data, split.train_rows);
  const std::vector<double> action_mean = MeanTargetPerAction(data, split.train_rows);
  std::vector<double> constant(static_cast<std::size_t>(data.rows), 0.0);
  for (int r = 0; r < data.rows; ++r) {
    const auto a = static_cast<std::size_t>(data.action(r));
    constant[static_cast<std::size_t>(r)] = a < action_mean.size() ? action_mean[a] : 0.0;
  }
  json val_metrics = StatsJson(EvaluateArgmax(data, val_groups, score));
  val_metrics["l1_m"] = MeanAbsError(data, split.val_rows, score);
  val_metrics["loss"] = result.history.back().val_loss;
  val_metrics["best_loss"] = result.best_val_loss;
  json train_metrics = StatsJson(EvaluateArgmax(data, train_groups, score));
  train_metrics["l1_m"] = MeanAbsError(data, split.train_rows, score);
  json constant_metrics = StatsJson(EvaluateArgmax(data, val_groups, constant));
  constant_metrics["l1_m"] = MeanAbsError(data, split.val_rows, constant);
  constant_metrics["per_action_mean_m"] = action_mean;
  const double samples = static_cast<double>(train.size()) * static_cast<double>(result.history.size());

  // 4. Write: config, history, figure, model, sidecar last.
  nn::MlpModel model{spec, st, trainer.params(), nn::FeatureLayoutHash(data.feature_names), config_hash};
  const fs::path model_dir = o.out / "model", fig_dir = o.out / "figures";
  fs::create_directories(model_dir);
  fs::create_directories(fig_dir);
  io::WriteFileAtomic(model_dir / "train_config.yaml", config_yaml);
  io::WriteFileAtomic(model_dir / "history.csv", HistoryCsv(result));
  WriteCurve(fig_dir / "training_curve.png", result, loss_name);
  const std::string model_sha = nn::SaveModel(model_dir / kModelFile, model);
  json side{
      {"format", "gtos-regret-mlp"},
      {"version", 1},
      {"model", {{"file", kModelFile}, {"sha256", model_sha}, {"format_version", nn::kModelFormatVersion},
                 {"sizes", spec.sizes}, {"activation", nn::ActivationName(spec.activation)},
                 {"parameters", nn::ParamLayout(spec).num_values()},
                 {"feature_layout_hash", model.feature_layout_hash}, {"train_config_hash", config_hash}}},
      {"features", {{"size", data.features}, {"names", data.feature_names}, {"standardized", cfg.standardize}}},
      {"dataset", {{"dir", fs::absolute(data.dir).lexically_normal().string()}, {"rows", data.rows},
                   {"config_hash", data.config_hash}, {"sidecar_sha256", data.sidecar_sha256}}},
      {"split", {{"by", "tree"}, {"train_trees", split.train_trees}, {"val_trees", split.val_trees},
                 {"train_rows", split.train_rows.size()}, {"val_rows", split.val_rows.size()},
                 {"val_infosets", val_groups.size()}}},
      {"training", {{"epochs", cfg.epochs}, {"epochs_run", result.history.size()}, {"best_epoch", result.best_epoch},
                    {"early_stopped", result.early_stopped}, {"restored_best", cfg.restore_best},
                    {"final_lr", result.history.back().lr}, {"steps", result.steps}, {"wall_s", result.seconds},
                    {"samples_per_s", result.seconds > 0 ? samples / result.seconds : 0.0}, {"threads", o.threads},
                    {"loss", cfg.loss}}},
      {"validation", val_metrics},
      {"train_set", train_metrics},
      {"baselines", {{"constant_per_action", constant_metrics},
                     {"uniform_random", StatsJson(UniformRandomArgmax(data, val_groups))}}},
  };
  io::WriteJsonAtomic(model_dir / kModelSidecar, side);
  return side;
}

}  // namespace gtos::trainer
