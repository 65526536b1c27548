#include "common/report/tables.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "common/config/run_config.h"
#include "common/core/csv.h"
#include "common/core/error.h"
#include "common/objective/online_racer.h"
#include "common/stats/ttest.h"
#include "common/io/atomic_file.h"

namespace gtos::report {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const char* const kKinds[] = {"non_gt", "random", "unseen"};

std::string KindLabel(const std::string& k) {
  if (k == "non_gt") return "non-GT";
  if (k == "random") return "random";
  if (k == "unseen") return "unseen";
  return k;
}

json ReadJson(const fs::path& p) {
  const json j = json::parse(ReadFileText(p), nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw Error(p.string() + ": not a JSON object (a stage report)");
  return j;
}

// A race stage's report.json, checked for the fields the tables read (types included): a file that
// is not one is refused with a line naming it and the field, never an exception of the JSON
// library.
void CheckRaceReport(const json& t, const fs::path& p) {
  auto bad = [&](const std::string& what) {
    throw Error(p.string() + ": " + what + " (not a race stage report; rerun --stages race)");
  };
  if (!t.contains("track") || !t["track"].is_string()) bad("'track' must be a string");
  if (!t.contains("seen_track") || !t["seen_track"].is_boolean()) bad("'seen_track' must be true or false");
  if (!t.contains("per_opponent_kind") || !t["per_opponent_kind"].is_object()) bad("'per_opponent_kind' must be an object");
  for (const auto& [kind, k] : t["per_opponent_kind"].items()) {
    const std::string where = "per_opponent_kind." + kind;
    if (!k.is_object()) bad("'" + where + "' must be an object");
    for (const char* f : {"games", "ego_variants"}) {
      if (!k.contains(f) || !k[f].is_number_integer()) bad("'" + where + "." + f + "' must be an integer");
    }
    for (const char* f : {"theta_differs_rate", "outcome_differs_rate"}) {
      if (!k.contains(f) || !k[f].is_number()) bad("'" + where + "." + f + "' must be a number");
    }
    for (const char* f : {"gt_win_rate_by_variant", "non_gt_win_rate_by_variant", "win_ttest_over_variants"}) {
      if (!k.contains(f) || !(k[f].is_object() || k[f].is_null())) bad("'" + where + "." + f + "' must be an object");
    }
    if (k.contains("variant_win_rates")) {
      const json& v = k["variant_win_rates"];
      if (!v.is_object() || !v.contains("gt") || !v.contains("non_gt") || !v["gt"].is_array() || !v["non_gt"].is_array()) {
        bad("'" + where + ".variant_win_rates' must hold the arrays gt and non_gt");
      }
      for (const char* side : {"gt", "non_gt"}) {
        for (const json& x : v[side]) {
          if (!x.is_number()) bad("'" + where + ".variant_win_rates." + side + "' must hold numbers");
        }
      }
    }
    if (k.contains("control") && !k["control"].is_null()) {
      const json& c = k["control"];
      if (!c.is_object() || !c.contains("variant_win_rates") || !c["variant_win_rates"].is_array()) {
        bad("'" + where + ".control' must hold the array variant_win_rates");
      }
      for (const json& x : c["variant_win_rates"]) {
        if (!x.is_number()) bad("'" + where + ".control.variant_win_rates' must hold numbers");
      }
    }
  }
}

double Num(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

std::string Fmt(const char* format, double x) {
  if (!std::isfinite(x)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

// The control ego's side of a cell (race.control_action at every decision), null when not raced.
json ControlCell(const json& k) {
  if (!k.contains("control") || !k["control"].is_object()) return nullptr;
  const json& c = k["control"];
  const json& t = c["gt_vs_control_ttest_over_variants"];
  return {{"win", c["win_rate_by_variant"]},
          {"variant_win_rates", c["variant_win_rates"]},
          {"gt_minus_control", t.is_object() ? t["mean_diff"] : json(nullptr)},
          {"p", t.is_object() ? t["p_two_sided"] : json(nullptr)}};
}

// One cell of Table 2 from one track report's opponent kind, at `decisions` (0: the race's own).
json Cell(const json& track, const std::string& kind, int decisions) {
  const json& per = track["per_opponent_kind"];
  if (!per.contains(kind)) return nullptr;
  json k = per[kind];
  if (decisions > 0) {
    const std::string d = std::to_string(decisions);
    if (!k.contains("by_decisions") || !k["by_decisions"].contains(d)) return nullptr;
    k = k["by_decisions"][d];
  }
  const json& t = k["win_ttest_over_variants"];
  json c = {{"games", k["games"]},
            {"ego_variants", k["ego_variants"]},
            {"gt", k["gt_win_rate_by_variant"]},
            {"non_gt", k["non_gt_win_rate_by_variant"]},
            {"diff", t.is_object() ? t["mean_diff"] : json(nullptr)},
            {"ci95", t.is_object() ? t["ci95"] : json(nullptr)},
            {"p", t.is_object() ? t["p_two_sided"] : json(nullptr)},
            {"theta_differs_rate", k["theta_differs_rate"]},
            {"outcome_differs_rate", k["outcome_differs_rate"]},
            {"variant_win_rates", k.contains("variant_win_rates") ? k["variant_win_rates"] : json(nullptr)},
            {"control", ControlCell(k)},
            {"per_start", {{"gt", k["gt_win_rate"]}, {"non_gt", k["non_gt_win_rate"]}, {"p", k["win_ttest_paired"].is_object() ? k["win_ttest_paired"]["p_two_sided"] : json(nullptr)}}}};
  return c;
}

std::string PooledCell(const json& p) {
  if (!p.is_object()) return "n/a";
  std::string ci;
  if (p["ci95"].is_array()) ci = " [" + Fmt("%+.3f", p["ci95"][0].get<double>()) + ", " + Fmt("%+.3f", p["ci95"][1].get<double>()) + "]";
  return Fmt("%+.3f", Num(p, "diff")) + ci + " (" + (p["p"].is_number() ? Fmt("%.2g", p["p"].get<double>()) : "n/a") + ", " +
         std::to_string(p["n"].get<int>()) + ")";
}

std::string MeanSd(const json& j) {
  if (!j.is_object()) return "n/a";
  return Fmt("%.3f", Num(j, "mean")) + " ± " + Fmt("%.3f", Num(j, "sd"));
}

}  // namespace

json PaperTable2() {
  return {{"source", "Zheng, Zhuang, Betz, Mangharam, AAMAS 2024, Table 2 (GT − non-GT win rate; p < 0.05 in four of six rows)"},
          {"non_gt", {{"seen", 0.054}, {"unseen", 0.075}}},
          {"random", {{"seen", 0.046}, {"unseen", 0.113}}},
          {"unseen", {{"seen", 0.011}, {"unseen", 0.009}}}};
}

json RunReport(const fs::path& run_dir) {
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec)) throw Error(run_dir.string() + ": not a run directory");
  json r = {{"run_dir", fs::absolute(run_dir).lexically_normal().string()}};
  const fs::path cfg = run_dir / "config.yaml";
  if (fs::is_regular_file(cfg, ec)) {
    const config::RunConfig c = config::LoadConfig(cfg);
    r["seed"] = c.run.seed;
    r["track"] = c.run.track;
    r["objective"] = {{"units", c.objective.units}, {"inverse_over", c.objective.inverse_over}};
    r["features"] = c.enumerate.features;
    r["game"] = {{"segments", c.enumerate.segments}, {"horizon_s", c.enumerate.horizon_s}, {"step", c.enumerate.step}};
    r["race_start"] = c.race.start;
  }
  std::vector<json> tracks;
  for (const auto& e : fs::directory_iterator(run_dir)) {
    const std::string name = e.path().filename().string();
    if (!e.is_directory() || !(name == "race" || name.rfind("race_", 0) == 0)) continue;
    const fs::path f = e.path() / "report.json";
    if (!fs::is_regular_file(f, ec)) continue;
    json t = ReadJson(f);
    CheckRaceReport(t, f);
    t["folder"] = name;
    tracks.push_back(std::move(t));
  }
  std::sort(tracks.begin(), tracks.end(), [](const json& a, const json& b) {
    const bool sa = a.value("seen_track", false), sb = b.value("seen_track", false);
    if (sa != sb) return sa;
    return a.value("track", std::string()) < b.value("track", std::string());
  });
  r["race_tracks"] = tracks;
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
  const fs::path times = run_dir / "stage_times.json";
  if (fs::is_regular_file(times, ec)) r["stage_times"] = ReadJson(times);
  const fs::path single = run_dir / "single" / "report.json";
  if (fs::is_regular_file(single, ec)) r["table1"] = ReadJson(single);
  return r;
}

json Summary(const std::vector<json>& runs, int decisions) {
  json rows = json::array();
  const json paper = PaperTable2();
  // The maps: every track of the first run, in its order (seen first).
  std::vector<std::pair<std::string, bool>> maps;
  if (!runs.empty()) {
    for (const json& t : runs.front()["race_tracks"]) maps.emplace_back(t["track"].get<std::string>(), t["seen_track"].get<bool>());
  }
  for (const char* kind : kKinds) {
    for (const auto& [map, seen] : maps) {
      json cells = json::array();
      bool present = false;
      for (const json& run : runs) {
        json cell = nullptr;
        for (const json& t : run["race_tracks"]) {
          if (t["track"] == map) cell = Cell(t, kind, decisions);
        }
        present = present || !cell.is_null();
        cells.push_back(cell);
      }
      if (!present) continue;
      int pos = 0, neg = 0, measured = 0;
      double sum = 0.0;
      for (const json& c : cells) {
        const double d = c.is_object() ? Num(c, "diff") : std::nan("");
        if (!std::isfinite(d)) continue;
        ++measured;
        sum += d;
        pos += d > 0;
        neg += d < 0;
      }
      // Pooled over the runs: every run's ego variants are an independent sample of the same
      // population of egos, so their paired win rates pool into one test (n = all variants).
      std::vector<double> pooled_gt, pooled_non_gt;
      for (const json& c : cells) {
        if (!c.is_object() || !c["variant_win_rates"].is_object()) continue;
        for (const json& x : c["variant_win_rates"]["gt"]) pooled_gt.push_back(x.get<double>());
        for (const json& x : c["variant_win_rates"]["non_gt"]) pooled_non_gt.push_back(x.get<double>());
      }
      std::vector<double> pooled_ctl, pooled_gt_ctl;  // runs with a control race
      for (const json& c : cells) {
        if (!c.is_object() || !c["control"].is_object() || !c["variant_win_rates"].is_object()) continue;
        for (const json& x : c["control"]["variant_win_rates"]) pooled_ctl.push_back(x.get<double>());
        for (const json& x : c["variant_win_rates"]["gt"]) pooled_gt_ctl.push_back(x.get<double>());
      }
      json pooled_control = nullptr;
      if (runs.size() > 1 && pooled_ctl.size() == pooled_gt_ctl.size() && pooled_ctl.size() >= 2) {
        const stats::PairedTTestResult t = stats::PairedTTest(pooled_gt_ctl, pooled_ctl);
        pooled_control = {{"n", t.n},
                          {"diff", t.mean_diff},
                          {"ci95", std::isfinite(t.ci_low) ? json::array({t.ci_low, t.ci_high}) : json(nullptr)},
                          {"p", std::isfinite(t.p_two_sided) ? json(t.p_two_sided) : json(nullptr)}};
      }
      json pooled = nullptr;
      if (runs.size() > 1 && pooled_gt.size() == pooled_non_gt.size() && pooled_gt.size() >= 2) {
        const stats::PairedTTestResult t = stats::PairedTTest(pooled_gt, pooled_non_gt);
        pooled = {{"n", t.n},
                  {"diff", t.mean_diff},
                  {"ci95", std::isfinite(t.ci_low) ? json::array({t.ci_low, t.ci_high}) : json(nullptr)},
                  {"p", std::isfinite(t.p_two_sided) ? json(t.p_two_sided) : json(nullptr)}};
      }
      json row = {{"opponent", kind},
                  {"map", map},
                  {"pooled_over_runs", pooled},
                  {"pooled_gt_minus_control", pooled_control},
                  {"seen_map", seen},
                  {"runs", cells},
                  {"mean_diff_over_runs", measured > 0 ? json(sum / measured) : json(nullptr)},
                  {"sign_holds_across_runs", measured == static_cast<int>(cells.size()) && (pos == measured || neg == measured) && measured > 0},
                  {"paper_diff", paper[kind][seen ? "seen" : "unseen"]}};
      rows.push_back(row);
    }
  }
  json seeds = json::array();
  for (const json& run : runs) seeds.push_back(run.value("seed", json(nullptr)));
  return {{"table2", {{"decisions", decisions}, {"rows", rows}, {"run_seeds", seeds}, {"paper", paper}}}};
}

std::string Markdown(const std::vector<json>& runs, int decisions, bool with_table1) {
  const json s = Summary(runs, decisions);
  const json& rows = s["table2"]["rows"];
  std::string md;
  std::string shape;
  if (!runs.empty() && !runs.front()["race_tracks"].empty()) {
    const json& t = runs.front()["race_tracks"][0];
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "%d ego variants × %d opponent variants × %d start lines × %d sides per cell; %s starts; "
                  "%d segments of %.1f s; outcome after %d decision(s)",
                  t.value("ego_variants", 0), t.value("opponent_variants", 0),
                  static_cast<int>(t.value("start_lines_s_m", json::array()).size()), t.value("sides", 0),
                  t.value("start", std::string("?")).c_str(), t.value("segments_per_race", 0), t.value("segment_s", 0.0),
                  decisions > 0 ? decisions : t.value("decisions_per_race", 0));
    shape = buf;
  }
  md += "### Table 2: head-to-head, GT ego vs non-GT ego\n\n";
  if (!shape.empty()) md += shape + ".\n\n";
  if (runs.size() <= 1) {
    md += "| opponent | map | GT ego win (mean ± SD over variants) | non-GT ego win | Δμ (GT − non-GT) [95 % CI] | p (paired over variants) | θ differs | outcome differs | control ego win | GT − control Δμ (p) | paper Δ |\n";
    md += "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const json& r : rows) {
      const json& c = r["runs"][0];
      if (!c.is_object()) continue;
      std::string ci = "n/a";
      if (c["ci95"].is_array() && c["ci95"][0].is_number() && c["ci95"][1].is_number()) {
        ci = "[" + Fmt("%+.3f", c["ci95"][0].get<double>()) + ", " + Fmt("%+.3f", c["ci95"][1].get<double>()) + "]";
      }
      md += "| " + KindLabel(r["opponent"]) + " | " + r["map"].get<std::string>() + (r["seen_map"].get<bool>() ? " (seen)" : " (unseen)") +
            " | " + MeanSd(c["gt"]) + " | " + MeanSd(c["non_gt"]) + " | " + Fmt("%+.3f", Num(c, "diff")) + " " + ci + " | " +
            Fmt("%.3g", Num(c, "p")) + " | " + Fmt("%.2f", Num(c, "theta_differs_rate")) + " | " +
            Fmt("%.2f", Num(c, "outcome_differs_rate")) + " | " + (c["control"].is_object() ? MeanSd(c["control"]["win"]) : "n/a") +
            " | " +
            (c["control"].is_object() ? Fmt("%+.3f", Num(c["control"], "gt_minus_control")) + " (" +
                                            Fmt("%.3g", Num(c["control"], "p")) + ")"
                                      : "n/a") +
            " | " + Fmt("%+.3f", r["paper_diff"].get<double>()) + " |\n";
    }
  } else {
    md += "| opponent | map |";
    std::string sep = "|---|---|";
    for (const json& seed : s["table2"]["run_seeds"]) {
      md += " seed " + (seed.is_number() ? std::to_string(seed.get<long long>()) : std::string("?")) + ": Δμ (p) |";
      sep += "---|";
    }
    md += " mean Δμ | sign holds across seeds | pooled over seeds: Δμ [95 % CI] (p, n variants) | pooled: GT − control Δμ [95 % CI] (p, n) | paper Δ |\n" +
          sep + "---|---|---|---|---|\n";
    for (const json& r : rows) {
      md += "| " + KindLabel(r["opponent"]) + " | " + r["map"].get<std::string>() + (r["seen_map"].get<bool>() ? " (seen)" : " (unseen)") + " |";
      for (const json& c : r["runs"]) {
        md += c.is_object() ? " " + Fmt("%+.3f", Num(c, "diff")) + " (" + Fmt("%.2g", Num(c, "p")) + ") |" : " n/a |";
      }
      md += " " + (r["mean_diff_over_runs"].is_number() ? Fmt("%+.3f", r["mean_diff_over_runs"].get<double>()) : "n/a") +
            " | " + (r["sign_holds_across_runs"].get<bool>() ? "yes" : "no") + " | " + PooledCell(r["pooled_over_runs"]) + " | " +
            PooledCell(r["pooled_gt_minus_control"]) + " | " + Fmt("%+.3f", r["paper_diff"].get<double>()) + " |\n";
    }
  }
  md += "\nGT: the game-theoretic ego (argmax of the regret model's prediction, moving in the Objective Space); non-GT: the "
        "same ego keeping its start policy; control: the same ego taking one fixed action (race.control_action) at every decision. Win: further along the track at the end. Paper: " +
        s["table2"]["paper"]["source"].get<std::string>() + ".\n";
  // Table 1, when the single-agent stage ran.
  bool any_table1 = false;
  for (const json& run : runs) any_table1 = any_table1 || run.contains("table1");
  if (any_table1 && with_table1) {
    for (const json& run : runs) {
      if (!run.contains("table1") || !run["table1"].is_object() || !run["table1"].contains("markdown") ||
          !run["table1"]["markdown"].is_string()) {
        continue;
      }
      md += "\n" + run["table1"]["markdown"].get<std::string>();
    }
  }
  return md;
}

std::string CompareMarkdown(const std::vector<json>& runs, int decisions) {
  std::string md =
      "| run | seed | units | F⁻¹ over | features | start | segment (s) | mean Δμ over the rows (rows > 0) | "
      "rows with p < 0.05 | outcome differs | mean GT − control Δμ (rows > 0) | held-out agreement (constant, random) |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const json& run : runs) {
    const json rows = Summary({run}, decisions)["table2"]["rows"];
    double sum = 0.0, outcome = 0.0, ctl_sum = 0.0;
    int n = 0, positive = 0, significant = 0, ctl_n = 0, ctl_positive = 0;
    for (const json& r : rows) {
      const json& c = r["runs"][0];
      const double d = Num(c, "diff"), p = Num(c, "p");
      if (!std::isfinite(d)) continue;
      ++n;
      sum += d;
      positive += d > 0;
      significant += std::isfinite(p) && p < 0.05;
      outcome += Num(c, "outcome_differs_rate");
      if (c["control"].is_object() && std::isfinite(Num(c["control"], "gt_minus_control"))) {
        ++ctl_n;
        ctl_sum += Num(c["control"], "gt_minus_control");
        ctl_positive += Num(c["control"], "gt_minus_control") > 0;
      }
    }
    const json& g = run.value("game", json::object());
    const double seg = g.is_object() && g.value("segments", 0) > 0 ? g.value("horizon_s", 0.0) / g["segments"].get<int>() : std::nan("");
    const json& obj = run.value("objective", json::object());
    const json& m = run.value("model", json::object());
    const std::string dir = run.value("run_dir", std::string("?"));
    md += "| " + fs::path(dir).filename().string() + " | " +
          (run.contains("seed") ? std::to_string(run["seed"].get<long long>()) : std::string("?")) + " | " +
          obj.value("units", std::string("?")) + " | " + obj.value("inverse_over", std::string("?")) + " | " +
          run.value("features", std::string("?")) + " | " + run.value("race_start", std::string("?")) + " | " +
          Fmt("%.1f", seg) + " | " + (n > 0 ? Fmt("%+.3f", sum / n) : std::string("n/a")) + " (" + std::to_string(positive) +
          "/" + std::to_string(n) + ") | " + std::to_string(significant) + "/" + std::to_string(n) + " | " +
          (n > 0 ? Fmt("%.2f", outcome / n) : std::string("n/a")) + " | " +
          (ctl_n > 0 ? Fmt("%+.3f", ctl_sum / ctl_n) + " (" + std::to_string(ctl_positive) + "/" + std::to_string(ctl_n) + ")"
                     : std::string("n/a")) +
          " | " + Fmt("%.3f", Num(m, "argmax_agreement")) + " (" +
          Fmt("%.3f", Num(m, "constant_per_action")) + ", " + Fmt("%.3f", Num(m, "uniform_random")) + ") |\n";
  }
  return md;
}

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
      list += (list.empty() ? "" : ", ") + std::string(objective::ActionName(static_cast<int>(a))) + " " +
              Fmt("%+.3f", pa[a].get<double>());
      if (best < 0 || pa[a].get<double>() > pa[static_cast<std::size_t>(best)].get<double>()) best = static_cast<int>(a);
    }
    if (best >= 0) {
      md += "\nThe constant per action always takes " + std::string(objective::ActionName(best)) +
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

std::string DecisionsMarkdown(const json& run) {
  std::string md;
  for (const json& t : run.value("race_tracks", json::array())) {
    const json& kinds = t.value("per_opponent_kind", json::object());
    if (!kinds.is_object()) continue;
    for (const char* kind : kKinds) {
      const json& k = kinds.value(kind, json());
      if (!k.is_object() || !k.contains("gt_action_counts") || !k["gt_action_counts"].is_array()) continue;
      const json& c = k["gt_action_counts"];
      double total = 0.0;
      for (const json& x : c) total += x.is_number() ? x.get<double>() : 0.0;
      if (md.empty()) {
        md = "\n### The GT ego's decisions\n\nShare of each action over all its decisions in the races; then the starts "
             "where it left the control's action at some decision (elsewhere the GT and control races are one race): "
             "how many, the GT ego's gap minus the control ego's there (m, paired over those starts), and the starts "
             "only one of the two won.\n\n| opponent | map | decisions |";
        std::string sep = "|---|---|---|";
        for (std::size_t a = 0; a < c.size(); ++a) {
          md += std::string(" ") + objective::ActionName(static_cast<int>(a)) + " |";
          sep += "---|";
        }
        md += " starts where GT leaves the control | GT − control gap there (m) [95 % CI] (p) | only GT wins / only control wins | collisions GT / control |";
        sep += "---|---|---|---|";
        md += "\n" + sep + "\n";
      }
      md += "| " + KindLabel(kind) + " | " + t.value("track", std::string("?")) + " | " + Fmt("%.0f", total) + " |";
      for (const json& x : c) {
        md += ' ';
        md += Fmt("%.2f", x.is_number() && total > 0 ? x.get<double>() / total : std::nan(""));
        md += " |";
      }
      const json dev = k.value("control", json()).is_object() ? k["control"].value("when_gt_deviates", json()) : json();
      if (dev.is_object()) {
        const json tt = dev.value("gt_minus_control_gap_ttest", json());
        std::string gap = "n/a";
        if (tt.is_object()) {
          gap = Fmt("%+.2f", Num(tt, "mean_diff"));
          const json ci = tt.value("ci95", json());
          if (ci.is_array() && ci.size() == 2 && ci[0].is_number() && ci[1].is_number()) {
            gap += " [" + Fmt("%+.2f", ci[0].get<double>()) + ", " + Fmt("%+.2f", ci[1].get<double>()) + "]";
          }
          gap += " (" + Fmt("%.2g", Num(tt, "p_two_sided")) + ")";
        }
        md += " " + Fmt("%.0f", Num(dev, "starts")) + " | " + gap + " | " + Fmt("%.0f", Num(dev, "gt_wins_control_loses")) +
              " / " + Fmt("%.0f", Num(dev, "control_wins_gt_loses")) + " | " + Fmt("%.0f", Num(dev, "gt_collisions")) + " / " +
              Fmt("%.0f", Num(dev, "control_collisions")) + " |";
      } else {
        md += " n/a | n/a | n/a | n/a |";
      }
      md += "\n";
    }
  }
  return md;
}

std::string StagesMarkdown(const json& run) {
  if (!run.contains("stage_times") || !run["stage_times"].is_object()) return "";
  std::string md = "\n### Stages (wall time of each stage's last call)\n\n| stage | wall (s) | executor | workers |\n|---|---|---|---|\n";
  double total = 0.0;
  for (const char* name : {"synthesize", "enumerate", "train", "race", "single"}) {
    const json& t = run["stage_times"].value(name, json());
    if (!t.is_object()) continue;
    total += std::isfinite(Num(t, "wall_s")) ? Num(t, "wall_s") : 0.0;
    md += std::string("| ") + name + " | " + Fmt("%.1f", Num(t, "wall_s")) + " | " +
          (t.contains("executor") && t["executor"].is_string() ? t["executor"].get<std::string>() : "?") + " | " +
          Fmt("%.0f", Num(t, "workers")) + " |\n";
  }
  md += "| total | " + Fmt("%.1f", total) + " | | |\n";
  return md;
}

void WriteRunReport(const fs::path& run_dir) {
  const json run = RunReport(run_dir);
  json out = Summary({run}, 0);
  out["run"] = run;
  if (!run["race_tracks"].empty()) {
    const json& t = run["race_tracks"][0];
    const int tree = t.value("tree_decisions", 0);
    if (tree > 0 && tree != t.value("decisions_per_race", 0)) out["table2_tree_shape"] = Summary({run}, tree)["table2"];
  }
  std::string md = "# GTOS run report\n\n" + Markdown({run}, 0);
  md += ModelMarkdown(run) + DecisionsMarkdown(run) + StagesMarkdown(run);
  if (out.contains("table2_tree_shape")) {
    md += "\nThe same races cut after the offline tree's " + std::to_string(run["race_tracks"][0]["tree_decisions"].get<int>()) +
          " decisions:\n\n" + Markdown({run}, run["race_tracks"][0]["tree_decisions"].get<int>(), false);
  }
  io::WriteJsonAtomic(run_dir / "report.json", out);
  io::WriteFileAtomic(run_dir / "report.md", md);
}

}  // namespace gtos::report
