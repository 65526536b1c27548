#include "coordinator/race_stage.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "common/core/error.h"
#include "common/io/atomic_file.h"
#include "common/jobs/runtime.h"
#include "common/stats/ttest.h"
#include "common/tasks/race_task.h"
#include "common/viz/plot.h"

namespace gtos::coord {
namespace fs = std::filesystem;
using tasks::RaceModel;
using tasks::RaceOutcome;
using tasks::RaceStart;
namespace {

nlohmann::json Finite(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

nlohmann::json TTestJson(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() < 2) return nullptr;
  const stats::PairedTTestResult t = stats::PairedTTest(a, b);
  return {{"n", a.size()},
          {"mean_diff", Finite(t.mean_diff)},
          {"t", Finite(t.t)},
          {"df", t.df},
          {"p_two_sided", Finite(t.p_two_sided)},
          {"p_greater", Finite(t.p_greater)},
          {"ci95", {Finite(t.ci_low), Finite(t.ci_high)}}};
}


void WriteFigures(const fs::path& dir, const std::string& prefix, const RaceModel& m,
                  const std::vector<RaceOutcome>& out, const nlohmann::json& per_kind) {
  fs::create_directories(dir);
  std::string x_label = "opponent kind (";
  for (std::size_t k = 0; k < m.kinds.size(); ++k) {
    if (k > 0) x_label += ", ";
    x_label += std::to_string(k) + ": " + m.kinds[k];
  }
  x_label += ')';
  Plot wins("Head-to-head win rate (paired starts)", x_label, "ego win rate");
  std::vector<double> x, gt, ng;
  for (std::size_t k = 0; k < m.kinds.size(); ++k) {
    x.push_back(static_cast<double>(k));
    gt.push_back(per_kind[m.kinds[k]]["gt_win_rate"].get<double>());
    ng.push_back(per_kind[m.kinds[k]]["non_gt_win_rate"].get<double>());
  }
  wins.Add({"GT ego (argmax predicted regret)", x, gt, Rgb{200, 40, 40}, SeriesStyle::kScatter, 8});
  wins.Add({"non-GT ego (start policy kept)", x, ng, Rgb{40, 80, 200}, SeriesStyle::kScatter, 8, 2, true});
  wins.SetXRange(-0.5, static_cast<double>(m.kinds.size()) - 0.5);
  wins.SetYRange(0.0, 1.0);
  SavePlots(dir / (prefix + "_win_rates.png"), {wins});

  Plot paths("GT ego decisions in the Objective Space (12 races, spread over the pairings)", "f_agg (m)",
             "f_res (s)");
  std::vector<double> px, py;
  for (int id = 0; id < m.pop.archive.size(); ++id) {
    px.push_back(m.pop.archive[id].v[0]);
    py.push_back(m.pop.archive[id].v[1]);
  }
  paths.Scatter("P_all", px, py, Rgb{170, 170, 170}, 3);
  const Rgb palette[4] = {{200, 40, 40}, {40, 140, 60}, {40, 80, 200}, {200, 130, 20}};
  const std::size_t stride = std::max<std::size_t>(1, out.size() / 12);
  for (std::size_t t = 0, drawn = 0; t < out.size() && drawn < 12; t += stride, ++drawn) {
    std::vector<double> vx, vy;
    for (const auto& p : out[t].gt.ego_v) {
      vx.push_back(p.v[0]);
      vy.push_back(p.v[1]);
    }
    paths.Add({drawn == 0 ? "ego V per segment (start: ring)" : "", vx, vy, palette[drawn % 4],
               SeriesStyle::kLineAndMarkers, 3});
    paths.Add({"", {vx.front()}, {vy.front()}, palette[drawn % 4], SeriesStyle::kScatter, 7, 2, true});
  }
  SavePlots(dir / (prefix + "_decisions.png"), {paths});
}

}  // namespace

namespace {

// The races' track: the run's, or options.track (an unseen-map experiment).
std::string RaceTrack(const config::RunConfig& config, const RaceStageOptions& options) {
  return options.track.empty() ? config.run.track : options.track;
}

fs::path ModelPath(const RaceStageOptions& options) {
  const fs::path p = options.model.empty() ? options.run_dir / "model" / "regret_mlp.gtosnn" : options.model;
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) {
    throw Error(p.string() + ": not found (run the train stage first: --stages train,race, or give --model)");
  }
  return p;
}

}  // namespace

std::string RaceStageFolder(const config::RunConfig& config, const RaceStageOptions& options) {
  const std::string track = RaceTrack(config, options);
  if (track == config.run.track) return "race";
  return "race_" + fs::path(track).filename().string();
}

nlohmann::json RunRaceStage(const config::RunConfig& config, const RaceStageOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path track_dir = config::ResolveTrack(RaceTrack(config, options), options.deploy_dir);
  const fs::path population_csv = options.run_dir / "population.csv";
  const fs::path model_path = ModelPath(options);
  const RaceModel model(config, population_csv, track_dir, options.lut_path, model_path);
  const std::string stage = RaceStageFolder(config, options);
  const int n = static_cast<int>(model.starts.size());

  const jobs::JobSpec job = tasks::RaceJob(config, options.run_id, stage, track_dir, population_csv, model_path);
  const std::vector<std::string> raw = jobs::RunIndexedTasks(
      options.jobs, options.workers, options.lut_path, job, n,
      nlohmann::json{{"starts", n}, {"races", 2 * n}, {"opponent_kinds", model.kinds}}.dump(), stage, "starts",
      options.progress);
  std::vector<RaceOutcome> out;
  out.reserve(raw.size());
  for (const std::string& r : raw) out.push_back(tasks::DecodeRaceOutcome(r));

  // games.csv and the per-kind statistics.
  std::string csv =
      "opponent_kind,ego_index,ego_id,opp_index,opp_id,side,line,start_s_m,gt_gap_m,gt_win,gt_collision,"
      "non_gt_gap_m,non_gt_win,non_gt_collision,gt_actions\n";
  struct Acc {
    std::vector<double> gt_win, ng_win, gt_gap, ng_gap;
    int gt_coll = 0, ng_coll = 0;
    std::array<int, 8> actions{};
  };
  std::map<std::string, Acc> acc;
  char buf[512];
  for (int t = 0; t < n; ++t) {
    const RaceStart& task = model.starts[static_cast<std::size_t>(t)];
    const RaceOutcome& o = out[static_cast<std::size_t>(t)];
    const std::string& kind = model.kinds[static_cast<std::size_t>(task.kind)];
    Acc& a = acc[kind];
    a.gt_win.push_back(o.gt.win() ? 1.0 : 0.0);
    a.ng_win.push_back(o.non_gt.win() ? 1.0 : 0.0);
    a.gt_gap.push_back(o.gt.gap_m);
    a.ng_gap.push_back(o.non_gt.gap_m);
    a.gt_coll += o.gt.collision;
    a.ng_coll += o.non_gt.collision;
    std::string acts;
    for (int x : o.gt.actions) {
      if (x >= 0 && x < 8) ++a.actions[static_cast<std::size_t>(x)];
      if (!acts.empty()) acts += ' ';
      acts += std::to_string(x);
    }
    std::snprintf(buf, sizeof(buf), "%s,%d,%d,%d,%d,%d,%d,%.17g,%.17g,%d,%d,%.17g,%d,%d,%s\n", kind.c_str(), task.ego,
                  model.pop.dpp1[static_cast<std::size_t>(task.ego)], task.opp, model.OpponentId(task), task.side,
                  task.line, model.line_s[static_cast<std::size_t>(task.line)], o.gt.gap_m, o.gt.win() ? 1 : 0,
                  o.gt.collision ? 1 : 0, o.non_gt.gap_m, o.non_gt.win() ? 1 : 0, o.non_gt.collision ? 1 : 0,
                  acts.c_str());
    csv += buf;
  }
  nlohmann::json per_kind = nlohmann::json::object();
  for (const std::string& kind : model.kinds) {
    const Acc& a = acc[kind];
    const double games = static_cast<double>(a.gt_win.size());
    nlohmann::json actions = nlohmann::json::array();
    for (int x = 0; x < model.g.num_actions(); ++x) actions.push_back(a.actions[static_cast<std::size_t>(x)]);
    per_kind[kind] = {{"games", a.gt_win.size()},
                      {"gt_win_rate", stats::Mean(a.gt_win)},
                      {"non_gt_win_rate", stats::Mean(a.ng_win)},
                      {"win_rate_gain", stats::Mean(a.gt_win) - stats::Mean(a.ng_win)},
                      {"win_ttest_paired", TTestJson(a.gt_win, a.ng_win)},
                      {"gt_mean_gap_m", stats::Mean(a.gt_gap)},
                      {"non_gt_mean_gap_m", stats::Mean(a.ng_gap)},
                      {"gap_ttest_paired", TTestJson(a.gt_gap, a.ng_gap)},
                      {"gt_collision_rate", games > 0 ? a.gt_coll / games : 0.0},
                      {"non_gt_collision_rate", games > 0 ? a.ng_coll / games : 0.0},
                      {"gt_action_counts", actions}};
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json report = {
      {"track", model.world.track.name()},
      {"seen_track", RaceTrack(config, options) == config.run.track},
      {"starts", n},
      {"races", 2 * n},
      {"segments_per_race", model.g.num_segments},
      {"segment_s", model.g.segment_seconds()},
      {"decisions_per_race", model.g.num_decisions()},
      {"ego_variants", model.pop.dpp1.size()},
      {"opponent_variants", model.pop.dpp2.size()},
      {"start_lines_s_m", model.line_s},
      {"sides", config.race.sides},
      {"model", {{"file", model_path.string()}, {"layout_hash", model.model.feature_layout_hash}}},
      {"win", "the ego is further along (start offsets counted) when the race ends; a collision ends it"},
      {"per_opponent_kind", per_kind},
      {"wall_s", wall}};
  const fs::path dir = options.run_dir / stage;
  fs::create_directories(dir);
  io::WriteFileAtomic(dir / "games.csv", csv);
  WriteFigures(options.run_dir / "figures", stage, model, out, per_kind);
  io::WriteJsonAtomic(dir / "report.json", report);
  return report;
}

}  // namespace gtos::coord
