#include "common/report/tables.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "common/config/run_config.h"
#include "common/core/csv.h"
#include "common/core/error.h"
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

double Num(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

std::string Fmt(const char* format, double x) {
  if (!std::isfinite(x)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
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
            {"per_start", {{"gt", k["gt_win_rate"]}, {"non_gt", k["non_gt_win_rate"]}, {"p", k["win_ttest_paired"].is_object() ? k["win_ttest_paired"]["p_two_sided"] : json(nullptr)}}}};
  return c;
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
  }
  std::vector<json> tracks;
  for (const auto& e : fs::directory_iterator(run_dir)) {
    const std::string name = e.path().filename().string();
    if (!e.is_directory() || !(name == "race" || name.rfind("race_", 0) == 0)) continue;
    const fs::path f = e.path() / "report.json";
    if (!fs::is_regular_file(f, ec)) continue;
    json t = ReadJson(f);
    t["folder"] = name;
    tracks.push_back(std::move(t));
  }
  std::sort(tracks.begin(), tracks.end(), [](const json& a, const json& b) {
    const bool sa = a.value("seen_track", false), sb = b.value("seen_track", false);
    if (sa != sb) return sa;
    return a.value("track", std::string()) < b.value("track", std::string());
  });
  r["race_tracks"] = tracks;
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
      json row = {{"opponent", kind},
                  {"map", map},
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

std::string Markdown(const std::vector<json>& runs, int decisions) {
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
    md += "| opponent | map | GT ego win (mean ± SD over variants) | non-GT ego win | Δμ (GT − non-GT) [95 % CI] | p (paired over variants) | θ differs | outcome differs | paper Δ |\n";
    md += "|---|---|---|---|---|---|---|---|---|\n";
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
            Fmt("%.2f", Num(c, "outcome_differs_rate")) + " | " + Fmt("%+.3f", r["paper_diff"].get<double>()) + " |\n";
    }
  } else {
    md += "| opponent | map |";
    std::string sep = "|---|---|";
    for (const json& seed : s["table2"]["run_seeds"]) {
      md += " seed " + (seed.is_number() ? std::to_string(seed.get<long long>()) : std::string("?")) + ": Δμ (p) |";
      sep += "---|";
    }
    md += " mean Δμ | sign holds across seeds | paper Δ |\n" + sep + "---|---|---|\n";
    for (const json& r : rows) {
      md += "| " + KindLabel(r["opponent"]) + " | " + r["map"].get<std::string>() + (r["seen_map"].get<bool>() ? " (seen)" : " (unseen)") + " |";
      for (const json& c : r["runs"]) {
        md += c.is_object() ? " " + Fmt("%+.3f", Num(c, "diff")) + " (" + Fmt("%.2g", Num(c, "p")) + ") |" : " n/a |";
      }
      md += " " + (r["mean_diff_over_runs"].is_number() ? Fmt("%+.3f", r["mean_diff_over_runs"].get<double>()) : "n/a") +
            " | " + (r["sign_holds_across_runs"].get<bool>() ? "yes" : "no") + " | " + Fmt("%+.3f", r["paper_diff"].get<double>()) +
            " |\n";
    }
  }
  md += "\nGT: the game-theoretic ego (argmax of the regret model's prediction, moving in the Objective Space); non-GT: the "
        "same ego keeping its start policy. Win: further along the track at the end. Paper: " +
        s["table2"]["paper"]["source"].get<std::string>() + ".\n";
  // Table 1, when the single-agent stage ran.
  bool any_table1 = false;
  for (const json& run : runs) any_table1 = any_table1 || run.contains("table1");
  if (any_table1) {
    for (const json& run : runs) {
      if (!run.contains("table1") || !run["table1"].contains("markdown")) continue;
      md += "\n" + run["table1"]["markdown"].get<std::string>();
    }
  }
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
  if (out.contains("table2_tree_shape")) {
    md += "\nThe same races cut after the offline tree's " + std::to_string(run["race_tracks"][0]["tree_decisions"].get<int>()) +
          " decisions:\n\n" + Markdown({run}, run["race_tracks"][0]["tree_decisions"].get<int>());
  }
  io::WriteJsonAtomic(run_dir / "report.json", out);
  io::WriteFileAtomic(run_dir / "report.md", md);
}

}  // namespace gtos::report
