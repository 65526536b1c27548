#include "common/regret/fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "common/core/error.h"
#include "common/core/file.h"
#include "common/core/random.h"
#include "common/io/atomic_file.h"
#include "common/io/sha256.h"
#include "common/nn/model_file.h"
#include "common/nn/standardizer.h"
#include "common/nn/train.h"
#include "common/viz/plot.h"
#include "common/config/run_config.h"
#include "common/regret/metrics.h"
#include "common/regret/regret_data.h"

namespace gtos::regret {
namespace fs = std::filesystem;
using nlohmann::json;
using config::TrainConfig;

namespace {

constexpr std::uint64_t kInnerSplitStream = 4;

nn::Samples MakeSamples(const RegretData& d, const nn::Standardizer& st, const std::vector<int>& rows,
                        const std::vector<double>& target) {
  nn::Samples s;
  s.x.resize(d.features, static_cast<Eigen::Index>(rows.size()));
  s.y.resize(1, static_cast<Eigen::Index>(rows.size()));
  for (std::size_t j = 0; j < rows.size(); ++j) {
    const auto r = static_cast<std::size_t>(rows[j]);
    const auto c = static_cast<Eigen::Index>(j);
    st.Apply(d.x.data() + r * static_cast<std::size_t>(d.features), s.x.col(c).data());
    s.y(0, c) = static_cast<float>(target[r]);
  }
  return s;
}

// The training target per row (train.target_center, train.target_baseline): y − c(infoset) − b(a),
// where c is the infoset's mean target (over all its rows: it only shifts an infoset's actions
// together, so the argmax is unchanged) and b(a) the mean of y − c per action over `base_rows`
// (all training trees, the inner selection trees included; never the held-out ones).
// offset[a] = b(a) is what the model adds back to the network's output.
struct Targets {
  std::vector<double> target;     // per row
  std::vector<double> center;     // per row, c of its infoset (0 without centering)
  std::vector<double> offset;     // per action index, b(a) (empty without a baseline)
};

Targets MakeTargets(const RegretData& d, const TrainConfig& cfg, const std::vector<int>& base_rows) {
  Targets t;
  t.center.assign(static_cast<std::size_t>(d.rows), 0.0);
  if (cfg.target_center == "infoset") {
    std::vector<int> all(static_cast<std::size_t>(d.rows));
    for (int r = 0; r < d.rows; ++r) all[static_cast<std::size_t>(r)] = r;
    for (const InfosetRows& g : GroupByInfoset(d, all)) {
      double sum = 0;
      for (int r : g.rows) sum += d.y64[static_cast<std::size_t>(r)];
      for (int r : g.rows) t.center[static_cast<std::size_t>(r)] = sum / static_cast<double>(g.rows.size());
    }
  }
  // Without a transform the target is the float32 target column itself, as before these options.
  const bool raw = cfg.target_center == "none" && cfg.target_baseline == "none";
  t.target.resize(static_cast<std::size_t>(d.rows));
  for (int r = 0; r < d.rows; ++r) {
    const auto i = static_cast<std::size_t>(r);
    t.target[i] = raw ? static_cast<double>(d.y[i]) : d.y64[i] - t.center[i];
  }
  if (cfg.target_baseline == "action_mean") {
    std::vector<double> sum, count;
    for (int r : base_rows) {
      const auto a = static_cast<std::size_t>(d.action(r));
      if (a >= sum.size()) sum.resize(a + 1, 0.0), count.resize(a + 1, 0.0);
      sum[a] += t.target[static_cast<std::size_t>(r)];
      count[a] += 1;
    }
    t.offset.resize(sum.size());
    for (std::size_t a = 0; a < sum.size(); ++a) t.offset[a] = count[a] > 0 ? sum[a] / count[a] : 0.0;
    for (int r = 0; r < d.rows; ++r) {
      const auto a = static_cast<std::size_t>(d.action(r));
      t.target[static_cast<std::size_t>(r)] -= a < t.offset.size() ? t.offset[a] : 0.0;
    }
  }
  return t;
}

// The model file's output offset: offset[a] on the one-hot column "action[a]" of the raw features,
// so that offset·x = offset[action] on every row (checked).
Eigen::VectorXf OffsetWeights(const RegretData& d, const std::vector<double>& offset) {
  Eigen::VectorXf w = Eigen::VectorXf::Zero(d.features);
  std::vector<int> col(offset.size(), -1);
  for (std::size_t a = 0; a < offset.size(); ++a) {
    const std::string name = "action[" + std::to_string(a) + "]";
    for (int j = 0; j < d.features; ++j) {
      if (d.feature_names[static_cast<std::size_t>(j)] == name) col[a] = j;
    }
    if (col[a] < 0) {
      throw Error((d.dir / "regret_dataset.json").string() + ": train.target_baseline: action_mean needs the one-hot feature '" +
                  name + "'");
    }
    w[col[a]] = static_cast<float>(offset[a]);
  }
  for (int r = 0; r < d.rows; ++r) {
    const float* x = d.x.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(d.features);
    for (std::size_t a = 0; a < offset.size(); ++a) {
      if (x[col[a]] != (static_cast<std::size_t>(d.action(r)) == a ? 1.0f : 0.0f)) {
        throw Error((d.dir / "regret_features.npy").string() + ": row " + std::to_string(r) +
                    ": the one-hot action columns disagree with the action in regret_meta.npy");
      }
    }
  }
  return w;
}

// Fills score[rows[j]] with the model's prediction for sample j, plus the action offset.
void Score(nn::Trainer* trainer, const nn::Samples& s, const std::vector<int>& rows, const RegretData& d,
           const std::vector<double>& offset, nn::Matrix<float>* pred, std::vector<double>* score) {
  trainer->Predict(s.x, pred);
  for (std::size_t j = 0; j < rows.size(); ++j) {
    const auto r = static_cast<std::size_t>(rows[j]);
    const auto a = static_cast<std::size_t>(d.action(rows[j]));
    (*score)[r] = (*pred)(0, static_cast<Eigen::Index>(j)) + (a < offset.size() ? offset[a] : 0.0);
  }
}

// Mean |score − (y − center)|: with target_center: infoset, the model's error on the centered target.
double MeanAbsError(const RegretData& d, const std::vector<int>& rows, const std::vector<double>& score,
                    const std::vector<double>& center) {
  double sum = 0;
  for (int r : rows) {
    const auto i = static_cast<std::size_t>(r);
    sum += std::abs(score[i] - (d.y64[i] - center[i]));
  }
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

json FitRegretModel(const FitOptions& o) {
  // 1. Read and check everything before writing anything; no output may be an input.
  if (!o.config.empty()) {
    for (const fs::path& out : {o.out / "model" / "train_config.yaml", o.out / "model" / "history.csv",
                                o.out / "model" / kModelFile, o.out / "model" / kModelSidecar,
                                o.out / "figures" / "training_curve.png"}) {
      RefuseOutputOntoInput(out, "--out", o.config);
    }
  }
  TrainConfig cfg = o.config.empty() ? TrainConfig{} : config::LoadTrainConfig(o.config);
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
  const std::string config_yaml = config::ToYaml(cfg);
  const std::string config_hash = io::Sha256Hex(config_yaml);

  // 2. Standardize on the training split and train. With select_fraction > 0 the training trees
  // are split again: the network fits the rest, and the plateau, early stopping and the best
  // epoch follow the inner trees, so the held-out trees play no part in training at all.
  const nn::Standardizer st = cfg.standardize ? nn::Standardizer::Fit(data.x, data.features, split.train_rows)
                                              : nn::Standardizer::Identity(data.features);
  const bool inner = cfg.select_fraction > 0;
  const TreeSplit inner_split =
      inner ? SplitRowsByTree(data, split.train_rows, cfg.select_fraction, DeriveSeed(cfg.seed, kInnerSplitStream))
            : TreeSplit{};
  const std::vector<int>& fit_rows = inner ? inner_split.train_rows : split.train_rows;
  const Targets tg = MakeTargets(data, cfg, split.train_rows);
  const Eigen::VectorXf offset_w = tg.offset.empty() ? Eigen::VectorXf() : OffsetWeights(data, tg.offset);
  const nn::Samples train = MakeSamples(data, st, split.train_rows, tg.target);
  const nn::Samples fit = inner ? MakeSamples(data, st, fit_rows, tg.target) : nn::Samples{};
  const nn::Samples sel = inner ? MakeSamples(data, st, inner_split.val_rows, tg.target) : nn::Samples{};
  const nn::Samples val = MakeSamples(data, st, split.val_rows, tg.target);
  nn::Trainer trainer(spec, topt);
  trainer.InitParams();
  const std::string loss_name = cfg.loss == "l1" ? "L1" : "L2";
  std::vector<double> score(static_cast<std::size_t>(data.rows), 0.0);
  const std::vector<InfosetRows> sel_groups = inner ? GroupByInfoset(data, inner_split.val_rows) : std::vector<InfosetRows>{};
  nn::Matrix<float> sel_pred(1, inner ? sel.size() : 1);
  nn::SelectScore select;
  if (cfg.select_by != "loss") {
    select = [&](nn::Trainer& t) {
      Score(&t, sel, inner_split.val_rows, data, tg.offset, &sel_pred, &score);
      const ArgmaxStats a = EvaluateArgmax(data, sel_groups, score);
      // Agreement, ties broken by the regret given up (below 1e-3 of an infoset's worth).
      return cfg.select_by == "agreement" ? -a.agreement + 1e-3 * a.given_up_mean : a.given_up_mean;
    };
  }
  nn::TrainResult result = nn::Train(inner ? fit : train, inner ? sel : val, &trainer, [&](const nn::EpochRecord& e) {
    if (!o.progress) return;
    std::fprintf(stderr, "train: epoch %d/%d  train %s %.5f  val %.5f  lr %.1e  %.1f s%s\n", e.epoch, cfg.epochs,
                 loss_name.c_str(), e.train_loss, e.val_loss, e.lr, e.seconds, e.best ? "  *best" : "");
  }, select);

  // 3. Evaluate: the model, a constant and a random predictor, on the held-out trees.
  for (const auto* part : {&split.train_rows, &split.val_rows}) {
    const nn::Samples& s = part == &split.train_rows ? train : val;
    nn::Matrix<float> pred(1, s.size());
    Score(&trainer, s, *part, data, tg.offset, &pred, &score);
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
  val_metrics["l1_m"] = MeanAbsError(data, split.val_rows, score, tg.center);
  val_metrics["loss"] = result.history.back().val_loss;
  val_metrics["best_loss"] = result.best_val_loss;
  json train_metrics = StatsJson(EvaluateArgmax(data, train_groups, score));
  train_metrics["l1_m"] = MeanAbsError(data, split.train_rows, score, tg.center);
  json constant_metrics = StatsJson(EvaluateArgmax(data, val_groups, constant));
  constant_metrics["l1_m"] = MeanAbsError(data, split.val_rows, constant, std::vector<double>(static_cast<std::size_t>(data.rows), 0.0));
  constant_metrics["per_action_mean_m"] = action_mean;
  const double samples = static_cast<double>(train.size()) * static_cast<double>(result.history.size());

  // 4. Write: config, history, figure, model, sidecar last.
  nn::MlpModel model{spec, st, trainer.params(), offset_w, nn::FeatureLayoutHash(data.feature_names), config_hash};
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
                    {"loss", cfg.loss}, {"weight_decay", cfg.weight_decay},
                    {"target_center", cfg.target_center}, {"target_baseline", cfg.target_baseline},
                    {"action_offset_m", tg.offset}, {"select_by", cfg.select_by},
                    {"select_fraction", cfg.select_fraction},
                    {"select_trees", inner ? inner_split.val_trees : std::vector<int>{}},
                    {"best_select_score", result.best_select}}},
      {"validation", val_metrics},
      {"train_set", train_metrics},
      {"baselines", {{"constant_per_action", constant_metrics},
                     {"uniform_random", StatsJson(UniformRandomArgmax(data, val_groups))}}},
  };
  io::WriteJsonAtomic(model_dir / kModelSidecar, side);
  return side;
}

}  // namespace gtos::regret
