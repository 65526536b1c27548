#include "coordinator/race_stage.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "common/core/csv.h"
#include "common/core/error.h"
#include "common/io/atomic_file.h"
#include "common/jobs/runtime.h"
#include "common/stats/ttest.h"
#include "common/tasks/enumerate_task.h"
#include "common/tasks/race_task.h"
#include "common/report/replay_figure.h"
#include "common/viz/plot.h"
#include "coordinator/synthesize.h"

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

nlohmann::json MeanSd(const std::vector<double>& x) {
  if (x.empty()) return nullptr;
  return {{"mean", stats::Mean(x)}, {"sd", x.size() >= 2 ? Finite(stats::SampleStdDev(x)) : nlohmann::json(nullptr)}};
}

// The outcomes of one opponent kind after `decisions` decisions.
struct Acc {
  std::vector<double> gt_win, ng_win, gt_gap, ng_gap;  // per start
  std::vector<double> gt_variant_wins, ng_variant_wins, variant_starts;  // per ego variant
  std::vector<double> ctl_win, ctl_variant_wins;  // the control ego (race.control_action), when raced
  int ctl_coll = 0;
  // The starts where the GT ego took another action than the control's at some decision: both
  // egos' gaps and collisions there (elsewhere the two races are the same race).
  std::vector<double> dev_gt_gap, dev_ctl_gap;
  int dev_gt_better = 0, dev_ctl_better = 0, dev_gt_coll = 0, dev_ctl_coll = 0;
  int gt_coll = 0, ng_coll = 0, theta_differs = 0, outcome_differs = 0;
  std::array<int, 8> actions{};
};

// Whether the GT ego drove another planner than the non-GT ego in a segment up to `decisions`.
bool ThetaDiffers(const RaceOutcome& o, int decisions) {
  const auto& a = o.gt.ego.inverse_ids;
  const auto& b = o.non_gt.ego.inverse_ids;
  for (std::size_t s = 0; s < a.size() && s < b.size() && static_cast<int>(s) <= decisions; ++s) {
    if (a[s] != b[s]) return true;
  }
  return false;
}

nlohmann::json KindJson(const Acc& a, int num_actions) {
  const double games = static_cast<double>(a.gt_win.size());
  std::vector<double> gt_rate, ng_rate;
  for (std::size_t i = 0; i < a.variant_starts.size(); ++i) {
    if (a.variant_starts[i] == 0) continue;
    gt_rate.push_back(a.gt_variant_wins[i] / a.variant_starts[i]);
    ng_rate.push_back(a.ng_variant_wins[i] / a.variant_starts[i]);
  }
  nlohmann::json actions = nlohmann::json::array();
  for (int x = 0; x < num_actions; ++x) actions.push_back(a.actions[static_cast<std::size_t>(x)]);
  nlohmann::json control = nullptr;
  if (!a.ctl_win.empty()) {
    std::vector<double> ctl_rate;
    for (std::size_t i = 0; i < a.variant_starts.size(); ++i) {
      if (a.variant_starts[i] > 0) ctl_rate.push_back(a.ctl_variant_wins[i] / a.variant_starts[i]);
    }
    control = {{"win_rate_by_variant", MeanSd(ctl_rate)},
               {"variant_win_rates", ctl_rate},
               {"gt_vs_control_ttest_over_variants", TTestJson(gt_rate, ctl_rate)},
               {"control_vs_non_gt_ttest_over_variants", TTestJson(ctl_rate, ng_rate)},
               {"win_rate", stats::Mean(a.ctl_win)},
               {"collision_rate", games > 0 ? a.ctl_coll / games : 0.0},
               // Where the GT ego left the control's action: does its choice gain on the control's?
               // (Per start, paired; the starts of one variant are not independent.)
               {"when_gt_deviates",
                {{"starts", a.dev_gt_gap.size()},
                 {"gt_minus_control_gap_ttest", TTestJson(a.dev_gt_gap, a.dev_ctl_gap)},
                 {"gt_wins_control_loses", a.dev_gt_better},
                 {"control_wins_gt_loses", a.dev_ctl_better},
                 {"gt_collisions", a.dev_gt_coll},
                 {"control_collisions", a.dev_ctl_coll}}}};
  }
  return {{"games", a.gt_win.size()},
          // The control ego (race.control_action at every decision): is the GT ego better than a
          // trivially moving one?
          {"control", control},
          {"ego_variants", gt_rate.size()},
          // The paper's statistics: per ego variant win rate, mean ± SD over variants, paired
          // t-test over variants (n = variants).
          {"gt_win_rate_by_variant", MeanSd(gt_rate)},
          {"non_gt_win_rate_by_variant", MeanSd(ng_rate)},
          {"variant_win_rates", {{"gt", gt_rate}, {"non_gt", ng_rate}}},
          {"win_ttest_over_variants", TTestJson(gt_rate, ng_rate)},
          // Per start (secondary: the starts of one variant are not independent).
          {"gt_win_rate", stats::Mean(a.gt_win)},
          {"non_gt_win_rate", stats::Mean(a.ng_win)},
          {"win_rate_gain", stats::Mean(a.gt_win) - stats::Mean(a.ng_win)},
          {"win_ttest_paired", TTestJson(a.gt_win, a.ng_win)},
          {"gt_mean_gap_m", stats::Mean(a.gt_gap)},
          {"non_gt_mean_gap_m", stats::Mean(a.ng_gap)},
          {"gap_ttest_paired", TTestJson(a.gt_gap, a.ng_gap)},
          {"gt_collision_rate", games > 0 ? a.gt_coll / games : 0.0},
          {"non_gt_collision_rate", games > 0 ? a.ng_coll / games : 0.0},
          // How often a decision mattered at all.
          {"theta_differs_rate", games > 0 ? a.theta_differs / games : 0.0},
          {"outcome_differs_rate", games > 0 ? a.outcome_differs / games : 0.0},
          {"gt_action_counts", actions}};
}

fs::path ModelPath(const StageContext& options) {
  const fs::path p = options.model.empty() ? options.run_dir / "model" / "regret_mlp.gtosnn" : options.model;
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) {
    throw Error(p.string() + ": not found (run the train stage first: --stages train,race, or give --model)");
  }
  return p;
}

void WriteFigures(const fs::path& dir, const std::string& prefix, const RaceModel& m, const std::vector<RaceOutcome>& out,
                  const nlohmann::json& per_kind) {
  fs::create_directories(dir);
  std::string x_label = "opponent kind (";
  for (std::size_t k = 0; k < m.kinds.size(); ++k) {
    if (k > 0) x_label += ", ";
    x_label += std::to_string(k) + ": " + m.kinds[k];
  }
  x_label += ')';
  Plot wins("Head-to-head win rate: mean over ego variants (whiskers: one SD)", x_label, "ego win rate");
  std::vector<double> x, gt, ng;
  for (std::size_t k = 0; k < m.kinds.size(); ++k) {
    const nlohmann::json& j = per_kind[m.kinds[k]];
    x.push_back(static_cast<double>(k));
    gt.push_back(j["gt_win_rate_by_variant"].is_object() ? j["gt_win_rate_by_variant"]["mean"].get<double>() : 0.0);
    ng.push_back(j["non_gt_win_rate_by_variant"].is_object() ? j["non_gt_win_rate_by_variant"]["mean"].get<double>()
                                                              : 0.0);
  }
  wins.Add({"GT ego (argmax predicted regret)", x, gt, Rgb{200, 40, 40}, SeriesStyle::kScatter, 8});
  wins.Add({"non-GT ego (start policy kept)", x, ng, Rgb{40, 80, 200}, SeriesStyle::kScatter, 8, 2, true});
  for (std::size_t k = 0; k < m.kinds.size(); ++k) {
    const nlohmann::json& j = per_kind[m.kinds[k]];
    for (const char* key : {"gt_win_rate_by_variant", "non_gt_win_rate_by_variant"}) {
      if (!j[key].is_object() || !j[key]["sd"].is_number()) continue;
      const double mu = j[key]["mean"].get<double>(), sd = j[key]["sd"].get<double>();
      const double dx = std::string(key) == "gt_win_rate_by_variant" ? -0.06 : 0.06;
      const Rgb c = dx < 0 ? Rgb{200, 40, 40} : Rgb{40, 80, 200};
      wins.Add({"", {x[k] + dx, x[k] + dx}, {std::max(0.0, mu - sd), std::min(1.0, mu + sd)}, c, SeriesStyle::kLine, 1});
    }
  }
  wins.SetXRange(-0.5, static_cast<double>(m.kinds.size()) - 0.5);
  wins.SetYRange(0.0, 1.0);
  SavePlots(dir / (prefix + "_win_rates.png"), {wins});

  // Fig. 5 of the paper: the GT ego's V path (commanded) and the located opponent's, in the
  // Objective Space, for races spread over the pairings.
  const bool raw = m.space.spec().units == objective::Units::kRaw;
  Plot paths("GT ego decisions in the Objective Space (solid: ego V per segment, ring = start; dashed: located opponent)",
             raw ? "f_agg (m)" : "f_agg (normalized)", raw ? "f_res (s)" : "f_res (normalized)");
  std::vector<double> px, py;
  for (int id = 0; id < m.pop.archive.size(); ++id) {
    const game::ObjectivePoint v = m.space.V(id);
    px.push_back(v.v[0]);
    py.push_back(v.v[1]);
  }
  paths.Scatter("P_all", px, py, Rgb{190, 190, 190}, 3);
  px.clear();
  py.clear();
  for (int id : m.space.inverse_ids()) {
    const game::ObjectivePoint v = m.space.V(id);
    px.push_back(v.v[0]);
    py.push_back(v.v[1]);
  }
  paths.Scatter("F^-1 set", px, py, Rgb{120, 160, 210}, 3);
  const Rgb palette[4] = {{200, 40, 40}, {40, 140, 60}, {40, 80, 200}, {200, 130, 20}};
  std::vector<std::size_t> chosen;  // races whose GT ego moved, spread over the starts
  for (std::size_t t = 0; t < out.size(); ++t) {
    if (!out[t].gt.ego.actions.empty()) chosen.push_back(t);
  }
  const std::size_t stride = std::max<std::size_t>(1, chosen.size() / 6);
  for (std::size_t c = 0, drawn = 0; c < chosen.size() && drawn < 6; c += stride, ++drawn) {
    const auto& r = out[chosen[c]].gt;
    std::vector<double> vx, vy, ox, oy;
    for (const auto& p : r.ego.v) {
      vx.push_back(p.v[0]);
      vy.push_back(p.v[1]);
    }
    for (const auto& p : r.ego.opp_located) {
      ox.push_back(p.v[0]);
      oy.push_back(p.v[1]);
    }
    const Rgb col = palette[drawn % 4];
    paths.Add({drawn == 0 ? "ego V" : "", vx, vy, col, SeriesStyle::kLineAndMarkers, 3});
    paths.Add({"", {vx.front()}, {vy.front()}, col, SeriesStyle::kScatter, 8, 2, true});
    paths.Add({drawn == 0 ? "located opponent" : "", ox, oy, col, SeriesStyle::kScatter, 4, 1, true});
  }
  SavePlots(dir / (prefix + "_decisions.png"), {paths});
}

// The paper's Fig. 4: one decision and its effect on the race. The first start (in start order)
// where the GT ego wins and the non-GT ego, from the same snapshot, loses, replayed with poses
// (common/report/replay_figure.h). Returns the start drawn (-1: no such start).
int WriteDecisionEffect(const config::RunConfig& config, const StageContext& options, const fs::path& track_dir,
                        const fs::path& model_path, const std::vector<RaceOutcome>& out, const fs::path& png) {
  int start = -1;
  for (std::size_t t = 0; t < out.size() && start < 0; ++t) {
    if (out[t].gt.win() && !out[t].non_gt.win() && !out[t].gt.ego.actions.empty()) start = static_cast<int>(t);
  }
  if (start < 0) return -1;
  const tasks::RaceReplay r =
      tasks::ReplayRaceStart(config, options.run_dir / "population.csv", track_dir, options.lut_path, model_path, start, 2);
  report::RenderRaceReplay(r, TrackModel::Load(track_dir), png);
  return start;
}

// One track's races: its job, games.csv, report.json and figures in run_dir/<folder>.
nlohmann::json RunTrack(const config::RunConfig& config, const StageContext& options, const std::string& track,
                        const std::string& folder) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path track_dir = config::ResolveTrack(track, options.deploy_dir);
  const fs::path population_csv = options.run_dir / "population.csv";
  const fs::path model_path = ModelPath(options);
  const RaceModel model(config, population_csv, tasks::SpaceFileOf(population_csv), track_dir, options.lut_path,
                        model_path);
  const int n = static_cast<int>(model.starts.size());
  const jobs::JobSpec job = tasks::RaceJob(config, options.run_id, folder, track_dir, population_csv, model_path);
  const std::vector<std::string> raw = jobs::RunIndexedTasks(
      options.jobs, options.workers, options.lut_path, job, n,
      nlohmann::json{{"track", model.world.track.name()}, {"starts", n}, {"races", 2 * n}, {"opponent_kinds", model.kinds}}
          .dump(),
      folder, "starts", options.progress);
  std::vector<RaceOutcome> out;
  out.reserve(raw.size());
  for (const std::string& r : raw) out.push_back(tasks::DecodeRaceOutcome(r));

  const int decisions = model.online.Decisions();
  const int tree = model.g.num_decisions();  // the offline tree's shape: m − 1
  std::vector<int> cuts = {decisions};
  if (tree != decisions && tree >= 1) cuts.push_back(tree);
  std::string csv =
      "opponent_kind,ego_index,ego_id,opp_index,opp_id,side,line,start_s_m,gt_gap_m,gt_win,gt_collision,"
      "non_gt_gap_m,non_gt_win,non_gt_collision,gt_actions,gt_gap_tree_m,gt_win_tree,non_gt_gap_tree_m,"
      "non_gt_win_tree,theta_differs,control_gap_m,control_win\n";
  std::map<std::pair<std::string, int>, Acc> acc;  // (kind, decisions)
  char buf[640];
  const std::size_t n_egos = model.egos.size();
  for (int t = 0; t < n; ++t) {
    const RaceStart& task = model.starts[static_cast<std::size_t>(t)];
    const RaceOutcome& o = out[static_cast<std::size_t>(t)];
    const std::string& kind = model.Kind(task);
    for (const int d : cuts) {
      Acc& a = acc[{kind, d}];
      if (a.variant_starts.empty()) {
        a.variant_starts.assign(n_egos, 0.0);
        a.gt_variant_wins.assign(n_egos, 0.0);
        a.ng_variant_wins.assign(n_egos, 0.0);
        a.ctl_variant_wins.assign(n_egos, 0.0);
      }
      const double gg = o.gt.GapAfter(d), ng = o.non_gt.GapAfter(d);
      const bool gw = gg > 0.0, nw = ng > 0.0;
      a.gt_win.push_back(gw ? 1.0 : 0.0);
      a.ng_win.push_back(nw ? 1.0 : 0.0);
      a.gt_gap.push_back(gg);
      a.ng_gap.push_back(ng);
      a.gt_coll += o.gt.CollisionBy(d);
      a.ng_coll += o.non_gt.CollisionBy(d);
      a.theta_differs += ThetaDiffers(o, d);
      a.outcome_differs += gw != nw;
      const auto i = static_cast<std::size_t>(task.ego);
      a.variant_starts[i] += 1.0;
      a.gt_variant_wins[i] += gw ? 1.0 : 0.0;
      a.ng_variant_wins[i] += nw ? 1.0 : 0.0;
      if (o.has_control) {
        const bool cw = o.control.GapAfter(d) > 0.0;
        a.ctl_win.push_back(cw ? 1.0 : 0.0);
        a.ctl_variant_wins[i] += cw ? 1.0 : 0.0;
        a.ctl_coll += o.control.CollisionBy(d);
        bool deviates = false;
        for (std::size_t x = 0; x < o.gt.ego.actions.size() && static_cast<int>(x) < d; ++x) {
          deviates = deviates || o.gt.ego.actions[x] != config.Get<stages::RaceSection>().control_action;
        }
        if (deviates) {
          const double cg = o.control.GapAfter(d);
          a.dev_gt_gap.push_back(gg);
          a.dev_ctl_gap.push_back(cg);
          a.dev_gt_better += gw && !cw;
          a.dev_ctl_better += cw && !gw;
          a.dev_gt_coll += o.gt.CollisionBy(d);
          a.dev_ctl_coll += o.control.CollisionBy(d);
        }
      }
      for (std::size_t x = 0; x < o.gt.ego.actions.size() && static_cast<int>(x) < d; ++x) {
        const int act = o.gt.ego.actions[x];
        if (act >= 0 && act < 8) ++a.actions[static_cast<std::size_t>(act)];
      }
    }
    std::string acts;
    for (int x : o.gt.ego.actions) {
      if (!acts.empty()) acts += ' ';
      acts += std::to_string(x);
    }
    std::snprintf(buf, sizeof(buf), "%s,%d,%d,%d,%d,%d,%d,%.17g,%.17g,%d,%d,%.17g,%d,%d,%s,%.17g,%d,%.17g,%d,%d,%s,%s\n",
                  kind.c_str(), task.ego, model.EgoId(task), task.opp, model.OpponentId(task), task.side, task.line,
                  model.line_s[static_cast<std::size_t>(task.line)], o.gt.gap_m, o.gt.win() ? 1 : 0,
                  o.gt.collision ? 1 : 0, o.non_gt.gap_m, o.non_gt.win() ? 1 : 0, o.non_gt.collision ? 1 : 0,
                  acts.c_str(), o.gt.GapAfter(tree), o.gt.GapAfter(tree) > 0 ? 1 : 0, o.non_gt.GapAfter(tree),
                  o.non_gt.GapAfter(tree) > 0 ? 1 : 0, ThetaDiffers(o, decisions) ? 1 : 0,
                  o.has_control ? FormatExact(o.control.gap_m).c_str() : "", o.has_control ? (o.control.win() ? "1" : "0") : "");
    csv += buf;
  }
  nlohmann::json per_kind = nlohmann::json::object();
  for (const std::string& kind : model.kinds) {
    nlohmann::json k = KindJson(acc[{kind, decisions}], model.g.num_actions());
    nlohmann::json by = nlohmann::json::object();
    for (const int d : cuts) by[std::to_string(d)] = KindJson(acc[{kind, d}], model.g.num_actions());
    k["by_decisions"] = by;
    per_kind[kind] = k;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool fresh = !model.pop.dpp3.empty() && !model.pop.dpp4.empty();
  nlohmann::json report = {
      {"track", model.world.track.name()},
      {"seen_track", track == config.run.track},
      {"starts", n},
      {"races", 2 * n},
      {"segments_per_race", decisions + 1},
      {"segment_s", model.g.segment_seconds()},
      {"decisions_per_race", decisions},
      {"decisions_reported", cuts},
      {"tree_decisions", tree},
      {"start", config.Get<stages::RaceSection>().start},
      {"lateral_m", config.Get<stages::RaceSection>().lateral_m},
      {"ego_variants", model.egos.size()},
      {"opponent_variants", model.non_gt.size()},
      {"agents", fresh ? "egos P_DPP3, non-GT opponents P_DPP4 (not used by the training trees)"
                       : "egos P_DPP1, non-GT opponents P_DPP2 (the training trees' agents)"},
      {"unseen_opponent", config.Get<stages::RaceSection>().unseen},
      {"control_action", config.Get<stages::RaceSection>().control_action},
      {"objective_space", {{"units", config.objective.units}, {"inverse_over", config.objective.inverse_over},
                           {"scale_f_agg_m", model.space.spec().scale.agg}, {"scale_f_res_s", model.space.spec().scale.res}}},
      {"features", config.Get<stages::EnumerateSection>().features},
      {"start_lines_s_m", model.line_s},
      {"sides", config.Get<stages::RaceSection>().sides},
      {"model", {{"file", model_path.string()}, {"layout_hash", model.model.feature_layout_hash}}},
      {"win", "the ego is further along (start offsets counted) after the given decisions; a collision ends the race"},
      {"per_opponent_kind", per_kind},
      {"wall_s", wall}};
  const fs::path dir = options.run_dir / folder;
  fs::create_directories(dir);
  io::WriteFileAtomic(dir / "games.csv", csv);
  WriteFigures(options.run_dir / "figures", folder, model, out, per_kind);
  report["decision_effect_figure"] = {
      {"file", "figures/" + folder + "_decision_effect.png"},
      {"start", WriteDecisionEffect(config, options, track_dir, model_path, out,
                                    options.run_dir / "figures" / (folder + "_decision_effect.png"))}};
  io::WriteJsonAtomic(dir / "report.json", report);
  return report;
}

}  // namespace

std::string RaceStageFolder(const config::RunConfig& config, const std::string& track) {
  if (track == config.run.track) return "race";
  return "race_" + config::TrackFolderName(track);  // "tracks/Monza/" is Monza too
}

std::vector<std::string> RaceStageTracks(const config::RunConfig& config, const StageContext& options) {
  if (!options.race_track.empty()) return {options.race_track};
  return stages::RaceTracks(config);
}

nlohmann::json RunRaceStage(const StageContext& options) {
  const config::RunConfig& config = *options.config;
  nlohmann::json all = nlohmann::json::array();
  for (const std::string& track : RaceStageTracks(config, options)) {
    nlohmann::json r = RunTrack(config, options, track, RaceStageFolder(config, track));
    r["folder"] = RaceStageFolder(config, track);
    all.push_back(std::move(r));
  }
  return {{"tracks", all}};
}

RaceSummary RaceSummaryOf(const nlohmann::json& all) {
  auto num = [](const nlohmann::json& j, const char* key) {
    return j.is_object() && j[key].is_number() ? j[key].get<double>() : std::nan("");
  };
  RaceSummary out;
  for (const nlohmann::json& r : all["tracks"]) {
    RaceSummary::Track t;
    t.track = r["track"].get<std::string>();
    t.folder = r["folder"].get<std::string>();
    t.races = r["races"].get<int>();
    t.wall_s = r["wall_s"].get<double>();
    for (const auto& [kind, k] : r["per_opponent_kind"].items()) {
      const nlohmann::json& tt = k["win_ttest_over_variants"];
      const nlohmann::json& gt = k["gt_win_rate_by_variant"];
      const nlohmann::json& ng = k["non_gt_win_rate_by_variant"];
      RaceSummary::Kind c;
      c.kind = kind;
      c.games = k["games"].get<int>();
      c.ego_variants = k["ego_variants"].get<int>();
      c.gt_mean = num(gt, "mean");
      c.gt_sd = num(gt, "sd");
      c.non_gt_mean = num(ng, "mean");
      c.non_gt_sd = num(ng, "sd");
      c.mean_diff = num(tt, "mean_diff");
      c.p = num(tt, "p_two_sided");
      c.theta_differs_rate = k["theta_differs_rate"].get<double>();
      c.outcome_differs_rate = k["outcome_differs_rate"].get<double>();
      c.gt_collision_rate = k["gt_collision_rate"].get<double>();
      c.non_gt_collision_rate = k["non_gt_collision_rate"].get<double>();
      t.kinds.push_back(std::move(c));
    }
    out.tracks.push_back(std::move(t));
  }
  return out;
}

void PrintRaceSummary(const RaceSummary& s, const StageContext& c, double) {
  for (const RaceSummary::Track& r : s.tracks) {
    for (const RaceSummary::Kind& k : r.kinds) {
      std::fprintf(stderr,
                   "race %s vs %s: %d starts, %d ego variants; win rate GT %.3f ± %.3f, non-GT %.3f ± %.3f "
                   "(Δ %+.3f, paired t-test over variants p = %.3g); θ differs in %.0f %% of starts, the outcome in "
                   "%.0f %%; collisions GT %.3f, non-GT %.3f\n",
                   r.track.c_str(), k.kind.c_str(), k.games, k.ego_variants, k.gt_mean, k.gt_sd, k.non_gt_mean,
                   k.non_gt_sd, k.mean_diff, k.p, 100 * k.theta_differs_rate, 100 * k.outcome_differs_rate,
                   k.gt_collision_rate, k.non_gt_collision_rate);
    }
    std::fprintf(stderr, "race (%s): %d races in %.1f s; outputs in %s/%s and %s/figures\n", r.track.c_str(), r.races,
                 r.wall_s, c.run_dir.c_str(), r.folder.c_str(), c.run_dir.c_str());
  }
}

GTOS_STAGE_RUN(race) {
  return StageRunOf<RaceSummary>(
      [](const StageContext& c) {
        VerifyPopulation(c);
        return RaceSummaryOf(RunRaceStage(c));
      },
      PrintRaceSummary);
}

}  // namespace gtos::coord
