#include "common/stages/race.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <string>

#include "common/config/section.h"
#include "common/config/stage.h"
#include "common/core/error.h"
#include "common/game/objective_game.h"
#include "common/stages/enumerate.h"
#include "common/stages/report_text.h"
#include "common/stages/synthesize.h"
#include "common/stats/ttest.h"

namespace gtos::stages {
namespace fs = std::filesystem;
using nlohmann::json;
namespace {

template <class V>
void VisitRace(RaceSection& s, V& v) {
  v.Int("lines", &s.lines, 1, 100000);
  v.Int("sides", &s.sides, 1, 2);
  v.String("start", &s.start);
  v.Double("lateral_m", &s.lateral_m, 0.0, 5.0);
  v.Int("decisions", &s.decisions, 0, 6);
  v.String("opponents", &s.opponents);
  v.String("unseen", &s.unseen);
  v.Int("max_pairings", &s.max_pairings, 0, 1000000);
  v.Int("control_action", &s.control_action, -1, 3);
  v.OptionalString("tracks", &s.tracks);
}

const char* const kKinds[] = {"non_gt", "random", "unseen"};

std::string KindLabel(const std::string& k) {
  if (k == "non_gt") return "non-GT";
  if (k == "random") return "random";
  if (k == "unseen") return "unseen";
  return k;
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

// The run's race*/report.json, seen map first (report.json's race_tracks).
void Collect(const fs::path& run_dir, json& r) {
  std::error_code ec;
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
}

// report.md's race sections after the tables: the GT ego's decisions and, when the races are
// longer than the offline tree, Table 2 again cut after the tree's m - 1 decisions (also in
// report.json as table2_tree_shape).
std::string Details(const json& run, json& out) {
  std::string md = DecisionsMarkdown(run);
  if (!run["race_tracks"].empty()) {
    const json& t = run["race_tracks"][0];
    const int tree = t.value("tree_decisions", 0);
    if (tree > 0 && tree != t.value("decisions_per_race", 0)) {
      out["table2_tree_shape"] = Table2Summary({run}, tree)["table2"];
      md += "\nThe same races cut after the offline tree's " + std::to_string(tree) + " decisions:\n\n" +
            Table2Markdown({run}, tree);
    }
  }
  return md;
}

}  // namespace

std::vector<std::string> RaceOpponentKinds(const RaceSection& race) {
  std::vector<std::string> out;
  std::string item;
  for (std::size_t i = 0; i <= race.opponents.size(); ++i) {
    if (i == race.opponents.size() || race.opponents[i] == ',') {
      if (item != "non_gt" && item != "random" && item != "unseen") {
        throw Error("race.opponents = \"" + race.opponents + "\": '" + item +
                    "' is not an opponent kind (a comma-separated list of non_gt, random, unseen)");
      }
      if (std::find(out.begin(), out.end(), item) != out.end()) {
        throw Error("race.opponents = \"" + race.opponents + "\": '" + item + "' is listed twice");
      }
      out.push_back(item);
      item.clear();
    } else if (race.opponents[i] != ' ') {
      item += race.opponents[i];
    }
  }
  return out;
}

std::vector<std::string> RaceTracks(const config::RunConfig& config) {
  if (config.Get<RaceSection>().tracks.empty()) return {config.run.track};
  std::vector<std::string> out;
  std::string item;
  const std::string& list = config.Get<RaceSection>().tracks;
  for (std::size_t i = 0; i <= list.size(); ++i) {
    if (i == list.size() || list[i] == ',') {
      if (item.empty()) throw Error("race.tracks = \"" + list + "\": an empty track name");
      if (std::find(out.begin(), out.end(), item) != out.end()) {
        throw Error("race.tracks = \"" + list + "\": '" + item + "' is listed twice");
      }
      out.push_back(item);
      item.clear();
    } else if (list[i] != ' ') {
      item += list[i];
    }
  }
  return out;
}

int RaceDecisions(const config::RunConfig& config) {
  const RaceSection& race = config.Get<RaceSection>();
  return race.decisions > 0 ? race.decisions : config.Get<EnumerateSection>().segments;
}

json PaperTable2() {
  return {{"source", "Zheng, Zhuang, Betz, Mangharam, AAMAS 2024, Table 2 (GT − non-GT win rate; p < 0.05 in four of six rows)"},
          {"non_gt", {{"seen", 0.054}, {"unseen", 0.075}}},
          {"random", {{"seen", 0.046}, {"unseen", 0.113}}},
          {"unseen", {{"seen", 0.011}, {"unseen", 0.009}}}};
}

json Table2Summary(const std::vector<json>& runs, int decisions) {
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

std::string Table2Markdown(const std::vector<json>& runs, int decisions) {
  const json s = Table2Summary(runs, decisions);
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
  return md;
}

std::string CompareMarkdown(const std::vector<json>& runs, int decisions) {
  std::string md =
      "| run | seed | units | F⁻¹ over | features | start | segment (s) | mean Δμ over the rows (rows > 0) | "
      "rows with p < 0.05 | outcome differs | mean GT − control Δμ (rows > 0) | held-out agreement (constant, random) |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const json& run : runs) {
    const json rows = Table2Summary({run}, decisions)["table2"]["rows"];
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
          md += std::string(" ") + game::ActionName(static_cast<int>(a)) + " |";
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

}  // namespace gtos::stages

GTOS_STAGE(race) {
  using stages::RaceSection;
  Stage stage;
  stage.name = "race";
  stage.summary = "GT vs non-GT ego head-to-head, win rates and paired t-tests";
  stage.section = Visited<RaceSection>(stage.name, [](auto& s, auto& v) { stages::VisitRace(s, v); });
  stage.check = [](const RunConfig& c, const std::string& where) {
    const RaceSection& race = c.Get<RaceSection>();
    OneOf(where, "race.start", race.start, {"side_by_side", "staggered"});
    OneOf(where, "race.unseen", race.unseen, {"frenet", "pursuit"});
    const int segments = c.Get<stages::EnumerateSection>().segments;
    if (race.decisions > segments) {
      throw Error(where + ": race.decisions = " + std::to_string(race.decisions) + " exceeds enumerate.segments = " +
                  std::to_string(segments) + " (the regret features hold m segments of history)");
    }
    try {
      stages::RaceOpponentKinds(race);
      stages::RaceTracks(c);
    } catch (const Error& err) {
      throw Error(where + ": " + err.what());
    }
  };
  // starts x 4 KiB; starts = eval_dpp_size^2 (dpp_size^2 when 0) x kinds (or max_pairings)
  // x sides x lines x maps.
  stage.memory = [](const RunConfig& c) {
    const stages::SynthesizeSection& s = c.Get<stages::SynthesizeSection>();
    const RaceSection& race = c.Get<RaceSection>();
    const double pairs = static_cast<double>(s.dpp_size) * s.dpp_size;
    std::size_t kinds = 1;
    for (char ch : race.opponents) kinds += ch == ',' ? 1 : 0;
    // The races' egos x opponents: the fresh evaluation subsets when drawn, else the trees' pairs.
    const double race_pairs = s.eval_dpp_size > 0 ? static_cast<double>(s.eval_dpp_size) * s.eval_dpp_size : pairs;
    const double pairings = race.max_pairings > 0 ? std::min<double>(race.max_pairings, race_pairs * static_cast<double>(kinds))
                                                  : race_pairs * static_cast<double>(kinds);
    double maps = 1.0;
    for (char ch : race.tracks) maps += ch == ',' ? 1.0 : 0.0;
    return MemoryNeed{4096.0 * pairings * race.sides * race.lines * maps,
                      "race.lines x race.sides (now " + std::to_string(race.lines) + " x " + std::to_string(race.sides) +
                          ") or race.max_pairings"};
  };
  stage.seed_stream = stages::kRaceSeedStream;
  stage.kinds = {{stages::kRaceKind, "worker"}};
  stage.report.collect = [](const std::filesystem::path& run_dir, const RunConfig* c, nlohmann::json& r) {
    if (c != nullptr) r["race_start"] = c->Get<RaceSection>().start;
    stages::Collect(run_dir, r);
  };
  stage.report.tables = [](const std::vector<nlohmann::json>& runs, int decisions) {
    return stages::Table2Markdown(runs, decisions);
  };
  stage.report.summary = [](const std::vector<nlohmann::json>& runs, int decisions, nlohmann::json& out) {
    out["table2"] = stages::Table2Summary(runs, decisions)["table2"];
  };
  stage.report.compare = [](const std::vector<nlohmann::json>& runs, int decisions) {
    return stages::CompareMarkdown(runs, decisions);
  };
  stage.report.details = stages::Details;
  stage.updates_report = true;
  return stage;
}
