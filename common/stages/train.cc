#include "common/stages/train.h"

#include <cmath>
#include <memory>
#include <string>
#include <utility>

#include "common/config/section.h"
#include "common/config/stage.h"
#include "common/config/train_config.h"
#include "common/game/objective_game.h"
#include "common/stages/enumerate.h"
#include "common/stages/report_text.h"

namespace gtos::stages {
namespace fs = std::filesystem;
using nlohmann::json;
namespace {

// The train: section has its own strict reader and canonical writer (train_config.h), which the
// trainer uses on a train: section alone; the run config hands it its part of the file.
class TrainSection final : public config::TypedSection<config::TrainConfig> {
 public:
  std::unique_ptr<config::Section> Clone() const override { return std::make_unique<TrainSection>(*this); }
  void Read(config::Reader& r) override {
    r.known_sections.emplace_back("train");
    if (const YAML::Node t = static_cast<const YAML::Node&>(r.root)["train"]; t) {
      YAML::Node only(YAML::NodeType::Map);
      only["train"] = t;
      YAML::Emitter e;
      e << only;
      value = config::ParseTrainConfig(e.c_str(), r.where);
    }
  }
  void Check(config::Checker& c) const override { (void)config::ParseTrainConfig(config::ToYaml(value), c.where); }
  void Write(config::Writer& w) const override { w.out += config::ToYaml(value); }
};

// The model's figures from its sidecar (model/regret_mlp.json), when the run has one.
void Collect(const fs::path& run_dir, json& r) {
  std::error_code ec;
  // The regret model's held-out figures (the train stage's sidecar), when the run has one.
  const fs::path sidecar = run_dir / "model" / "regret_mlp.json";
  if (fs::is_regular_file(sidecar, ec)) {
    const json m = ReadJson(sidecar);
    auto agreement = [](const json& j) { return j.is_object() ? j.value("argmax_agreement", std::nan("")) : std::nan(""); };
    json b = m.value("baselines", json::object());
    if (!b.is_object()) b = json::object();
    r["model"] = {{"argmax_agreement", agreement(m.value("validation", json::object()))},
                  {"constant_per_action", agreement(b.value("constant_per_action", json::object()))},
                  {"uniform_random", agreement(b.value("uniform_random", json::object()))}};
    // The held-out figures of the model and its two baselines, and how training ended.
    auto figures = [](const json& j) {
      json f = json::object();
      if (!j.is_object()) return f;
      for (const char* k : {"argmax_agreement", "regret_given_up_mean_m", "regret_given_up_when_differs_m", "l1_m",
                            "infosets", "differs"}) {
        if (j.contains(k) && j[k].is_number()) f[k] = j[k];
      }
      return f;
    };
    json held = {{"model", figures(m.value("validation", json::object()))},
                 {"constant_per_action", figures(b.value("constant_per_action", json::object()))},
                 {"uniform_random", figures(b.value("uniform_random", json::object()))}};
    const json split = m.value("split", json::object());
    if (split.is_object() && split.contains("val_trees") && split["val_trees"].is_array()) {
      held["trees"] = split["val_trees"].size();
    }
    const json per_action = b.value("constant_per_action", json::object()).value("per_action_mean_m", json());
    if (per_action.is_array()) held["per_action_mean_regret_m"] = per_action;
    r["model"]["held_out"] = held;
    const json tr = m.value("training", json::object());
    if (tr.is_object()) {
      json t = json::object();
      for (const char* k : {"epochs", "epochs_run", "best_epoch", "early_stopped", "wall_s"}) {
        if (tr.contains(k) && (tr[k].is_number() || tr[k].is_boolean())) t[k] = tr[k];
      }
      r["model"]["training"] = t;
    }
  }
}

}  // namespace

std::string ModelMarkdown(const json& run) {
  if (!run.contains("model") || !run["model"].is_object() || !run["model"].contains("held_out")) return "";
  const json& h = run["model"]["held_out"];
  std::string md = "\n### The regret model on held-out trees\n\n";
  if (h.contains("trees") && h["model"].contains("infosets")) {
    md += Fmt("%.0f", Num(h, "trees")) + " trees held out (" + Fmt("%.0f", Num(h["model"], "infosets")) +
          " infosets). Agreement: the predicted argmax is the true argmax of the converged regret; regret given up: "
          "true max regret minus the true regret of the predicted argmax (m), over all infosets and over those where "
          "the two differ.\n\n";
  }
  md += "| predictor | argmax agreement | regret given up (m) | when it differs (m) |\n|---|---|---|---|\n";
  const std::pair<const char*, const char*> rows[] = {{"model", "regret MLP"},
                                                      {"constant_per_action", "constant per action (train-set mean)"},
                                                      {"uniform_random", "uniform random"}};
  for (const auto& [key, label] : rows) {
    if (!h.contains(key)) continue;
    const json& f = h[key];
    md += std::string("| ") + label + " | " + Fmt("%.3f", Num(f, "argmax_agreement")) + " | " +
          Fmt("%.3f", Num(f, "regret_given_up_mean_m")) + " | " + Fmt("%.3f", Num(f, "regret_given_up_when_differs_m")) +
          " |\n";
  }
  if (h.contains("per_action_mean_regret_m")) {
    const json& pa = h["per_action_mean_regret_m"];
    std::string list;
    int best = -1;
    for (std::size_t a = 0; a < pa.size(); ++a) {
      if (!pa[a].is_number()) continue;
      list += (list.empty() ? "" : ", ") + std::string(game::ActionName(static_cast<int>(a))) + " " +
              Fmt("%+.3f", pa[a].get<double>());
      if (best < 0 || pa[a].get<double>() > pa[static_cast<std::size_t>(best)].get<double>()) best = static_cast<int>(a);
    }
    if (best >= 0) {
      md += "\nThe constant per action always takes " + std::string(game::ActionName(best)) +
            " (mean converged regret per action over the training rows, m: " + list + ").\n";
    }
  }
  if (run["model"].contains("training") && run["model"]["training"].is_object()) {
    const json& t = run["model"]["training"];
    md += "\nTraining: " + Fmt("%.0f", Num(t, "epochs_run")) + " of " + Fmt("%.0f", Num(t, "epochs")) + " epochs" +
          (t.value("early_stopped", false) ? " (stopped early; best epoch " + Fmt("%.0f", Num(t, "best_epoch")) + ")" : "") +
          ", " + Fmt("%.1f", Num(t, "wall_s")) + " s.\n";
  }
  return md;
}

}  // namespace gtos::stages

GTOS_STAGE(train) {
  Stage stage;
  stage.name = "train";
  stage.summary = "the regret MLP on the dataset (a gtos-trainer with --executor dds)";
  stage.section = {typeid(TrainConfig), [] { return std::make_unique<stages::TrainSection>(); }};
  stage.section_last = true;
  // The dataset x 3 + EstimateModelBytes(train, 9m + 4).
  stage.memory = [](const RunConfig& c) {
    return MemoryNeed{3.0 * stages::DatasetBytes(c) +
                          EstimateModelBytes(c.Get<TrainConfig>(), 9 * c.Get<stages::EnumerateSection>().segments + 4),
                      "the dataset (synthesize.dpp_size, enumerate.max_pairs, enumerate.segments) or train.hidden"};
  };
  stage.kinds = {{stages::kTrainKind, "trainer"}};
  stage.report.collect = [](const std::filesystem::path& run_dir, const RunConfig*, nlohmann::json& r) {
    stages::Collect(run_dir, r);
  };
  stage.report.details = [](const nlohmann::json& run, nlohmann::json&) { return stages::ModelMarkdown(run); };
  return stage;
}
