#include "coordinator/single_stage.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "common/config/seeds.h"
#include "common/core/error.h"
#include "common/core/file.h"
#include "common/io/atomic_file.h"
#include "common/io/sha256.h"
#include "common/objective/population_file.h"
#include "common/objective/space.h"
#include "common/stats/ttest.h"
#include "common/stages/race.h"
#include "common/stages/single.h"
#include "common/tasks/ppo_task.h"
#include "common/tasks/single_task.h"
#include "common/viz/plot.h"
#include "coordinator/synthesize.h"

namespace gtos::coord {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string Fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

struct Row {
  std::string label;
  std::vector<int> agents;  // indices into the job's agent list
};

struct Cell {
  int trials = 0, successes = 0, collisions = 0;
  double time_mean = 0.0, time_sd = 0.0;
};

Cell Summarize(const std::vector<const tasks::SingleTrial*>& ts) {
  Cell c;
  std::vector<double> times;
  for (const tasks::SingleTrial* t : ts) {
    ++c.trials;
    if (t->collision) ++c.collisions;
    if (t->success) times.push_back(t->race_time);
  }
  c.successes = static_cast<int>(times.size());
  if (!times.empty()) c.time_mean = stats::Mean(times);
  if (times.size() > 1) c.time_sd = stats::SampleStdDev(times);
  return c;
}

json CellJson(const Cell& c) {
  return {{"trials", c.trials},
          {"successes", c.successes},
          {"success_rate", c.trials > 0 ? static_cast<double>(c.successes) / c.trials : 0.0},
          {"collisions", c.collisions},
          {"time_mean_s", c.successes > 0 ? json(c.time_mean) : json(nullptr)},
          {"time_sd_s", c.successes > 0 ? json(c.time_sd) : json(nullptr)}};
}

// Trains (or reuses) the PPO policy of one mode; returns its file.
fs::path PpoPolicy(const config::RunConfig& config, const StageContext& o, const fs::path& seen_dir,
                   const std::string& mode, int mode_index, json* summary) {
  const std::vector<jobs::AssetFile> assets = jobs::TrackAssets(seen_dir);
  const std::string track_asset = "track/" + seen_dir.filename().string();
  jobs::JobSpec job;
  job.run_id = o.run_id;
  job.job_id = o.run_id + "/single/ppo_" + mode;
  job.kind = tasks::kKindSinglePpo;
  job.assets = assets;
  const std::uint64_t seed =
      DeriveSeed(config::StageSeed(config.run.seed, stages::kSingleSeedStream), 100 + static_cast<std::uint64_t>(mode_index));
  job.spec = json{{"track", track_asset}, {"mode", mode}, {"steps", config.Get<stages::SingleSection>().ppo_steps}, {"seed", seed}, {"threads", o.workers}}
                 .dump();
  // The policy is kept only for the same spec, track files and results semantics (issue 25).
  std::string key = job.spec + "\nsemantics " + std::to_string(jobs::kResultsSemanticsVersion);
  for (const jobs::AssetFile& a : assets) key += "\n" + a.name + " " + a.sha256;
  const std::string spec_sha = io::Sha256Hex(key);
  const fs::path dir = o.run_dir / "single" / ("ppo_" + mode);
  const fs::path policy = dir / "policy.gtospol", sum = dir / "summary.json";
  std::error_code ec;
  if (fs::is_regular_file(policy, ec) && fs::is_regular_file(sum, ec)) {
    const json old = json::parse(ReadRegularFile(sum, "PPO summary"), nullptr, false);
    if (!old.is_discarded() && old.is_object() && old.value("spec_sha256", std::string()) == spec_sha &&
        old.value("policy_sha256", std::string()) == io::Sha256Hex(ReadRegularFile(policy, "PPO policy"))) {
      if (o.progress) std::fprintf(stderr, "single: PPO %s kept from %s (same spec)\n", mode.c_str(), dir.c_str());
      *summary = old;
      return policy;
    }
  }
  const std::vector<std::string> raw =
      jobs::RunIndexedTasks(o.jobs, o.workers, o.lut_path, job, 1, json{{"ppo", mode}}.dump(), "single.ppo " + mode,
                            "policies", o.progress);
  const tasks::PpoResult r = tasks::DecodePpoResult(raw.at(0));
  fs::create_directories(dir);
  io::WriteFileAtomic(policy, r.policy);
  json s = r.summary;
  s["spec_sha256"] = spec_sha;
  s["policy_sha256"] = io::Sha256Hex(r.policy);
  io::WriteJsonAtomic(sum, s);
  *summary = s;
  return policy;
}

}  // namespace

json PaperTable1() {
  return {{"source", "Zheng et al., Table 1 (2 laps, 20 trials)"},
          {"rows",
           {{{"agent", "ours (no CFR)"}, {"seen", {{"success_rate", 1.0}, {"time_s", 48.5}}}, {"unseen", {{"success_rate", 1.0}, {"time_s", 50.8}}}},
            {{"agent", "PPO (discrete)"}, {"seen", {{"success_rate", 0.3}, {"time_s", "~64-67"}}}, {"unseen", {{"success_rate", 0.25}, {"time_s", "~64-67"}}}},
            {{"agent", "PPO (continuous)"}, {"seen", {{"success_rate", 0.0}}}, {"unseen", {{"success_rate", 0.0}}}}}}};
}

json RunSingleStage(const StageContext& o) {
  const config::RunConfig& config = *o.config;
  const auto t0 = std::chrono::steady_clock::now();
  const stages::SingleSection& sc = config.Get<stages::SingleSection>();
  const objective::Population pop = objective::ReadPopulation(o.run_dir / "population.csv");
  std::vector<int> egos = !pop.dpp3.empty() ? pop.dpp3 : pop.dpp1;
  if (sc.egos > 0 && static_cast<int>(egos.size()) > sc.egos) egos.resize(static_cast<std::size_t>(sc.egos));
  const std::vector<std::string> track_names = stages::RaceTracks(config);
  std::vector<fs::path> track_dirs;
  for (const std::string& t : track_names) track_dirs.push_back(config::ResolveTrack(t, o.deploy_dir));

  // The agents and the table's rows.
  std::vector<tasks::SingleAgent> agents;
  std::vector<Row> rows;
  rows.push_back({"lattice, no CFR (" + std::string(!pop.dpp3.empty() ? "P_DPP3" : "P_DPP1") + " egos)", {}});
  for (int id : egos) {
    tasks::SingleAgent a;
    a.name = "lattice #" + std::to_string(id);
    a.kind = "lattice";
    a.theta = objective::ThetaOf(pop.archive[id]);
    rows.back().agents.push_back(static_cast<int>(agents.size()));
    agents.push_back(a);
  }
  std::vector<jobs::AssetFile> assets;
  for (const fs::path& d : track_dirs) {
    for (const jobs::AssetFile& a : jobs::TrackAssets(d)) assets.push_back(a);
  }
  json ppo = json::object();
  const std::vector<std::string> modes = stages::SinglePpoModes(sc);
  for (std::size_t m = 0; m < modes.size(); ++m) {
    json summary;
    const fs::path policy = PpoPolicy(config, o, track_dirs.at(0), modes[m], static_cast<int>(m), &summary);
    ppo[modes[m]] = summary;
    tasks::SingleAgent a;
    a.name = "PPO (" + modes[m] + ")";
    a.kind = "ppo";
    a.policy = "policy/" + modes[m] + ".gtospol";
    assets.push_back(jobs::FileAsset(a.policy, policy));
    rows.push_back({a.name, {static_cast<int>(agents.size())}});
    agents.push_back(a);
  }
  {
    tasks::SingleAgent a;
    a.name = "Frenet planner";
    a.kind = "frenet";
    rows.push_back({a.name + " (the unseen opponent's)", {static_cast<int>(agents.size())}});
    agents.push_back(a);
  }

  jobs::JobSpec job;
  job.run_id = o.run_id;
  job.job_id = o.run_id + "/single/0";
  job.kind = tasks::kKindSingleTrials;
  job.assets = assets;
  json tracks = json::array();
  for (const fs::path& d : track_dirs) tracks.push_back("track/" + d.filename().string());
  const std::uint64_t seed = config::StageSeed(config.run.seed, stages::kSingleSeedStream);
  job.spec = json{{"tracks", tracks}, {"trials", sc.trials}, {"laps", sc.laps}, {"seed", seed},
                  {"agents", tasks::SingleAgentsJson(agents)}}
                 .dump();
  const int nt = static_cast<int>(track_dirs.size());
  const int n = static_cast<int>(agents.size()) * nt;
  const std::vector<std::string> raw = jobs::RunIndexedTasks(
      o.jobs, o.workers, o.lut_path, job, n, json{{"agents", agents.size()}, {"tracks", nt}, {"trials", sc.trials}}.dump(),
      "single", "agent-tracks", o.progress);
  std::vector<tasks::SingleResult> res;
  for (int i = 0; i < n; ++i) {
    res.push_back(tasks::DecodeSingleResult(raw[static_cast<std::size_t>(i)]));
    const tasks::SingleResult& r = res.back();
    if (r.agent != i / nt || r.track != i % nt || static_cast<int>(r.trials.size()) != sc.trials) {
      throw Error("single: the result of task " + std::to_string(i) + " is for another agent, track or trial count");
    }
  }

  // trials.csv, the cells, the figure.
  const fs::path dir = o.run_dir / "single";
  fs::create_directories(dir);
  std::string csv = "agent,kind,track,trial,success,collision,timed_out,laps,race_time_s,progress_m,start_x,start_y,start_yaw\n";
  char buf[512];
  for (const tasks::SingleResult& r : res) {
    const tasks::SingleAgent& a = agents[static_cast<std::size_t>(r.agent)];
    for (const tasks::SingleTrial& t : r.trials) {
      std::snprintf(buf, sizeof buf, "%s,%s,%s,%d,%d,%d,%d,%d,%.17g,%.17g,%.17g,%.17g,%.17g\n", a.name.c_str(), a.kind.c_str(),
                    track_names[static_cast<std::size_t>(r.track)].c_str(), t.trial, t.success, t.collision, t.timed_out,
                    t.laps_completed, t.race_time, t.progress, t.start_x, t.start_y, t.start_yaw);
      csv += buf;
    }
  }
  io::WriteFileAtomic(dir / "trials.csv", csv);

  json out;
  out["trials_per_agent"] = sc.trials;
  out["laps"] = sc.laps;
  out["tracks"] = track_names;
  out["ppo"] = ppo;
  out["paper"] = PaperTable1();
  json jrows = json::array();
  std::string md = "### Table 1: single agent, " + std::to_string(sc.laps) + " laps, " + std::to_string(sc.trials) +
                   " trials per agent and map\n\n| agent |";
  std::string sep = "|---|";
  for (std::size_t t = 0; t < track_names.size(); ++t) {
    const std::string map = track_names[t] + (t == 0 ? " (seen)" : " (unseen)");
    md += " " + map + ": success | " + map + ": time (s) |";
    sep += "---|---|";
  }
  md += "\n" + sep + "\n";
  std::vector<Plot> panels;
  Plot success("Table 1: success rate (" + std::to_string(sc.laps) + " laps alone)", "agent (row)", "success rate");
  Plot times("Table 1: time of the successes", "agent (row)", "time (s)");
  const Rgb colors[4] = {{200, 40, 40}, {40, 90, 200}, {40, 140, 60}, {200, 130, 20}};
  for (std::size_t ri = 0; ri < rows.size(); ++ri) {
    const Row& row = rows[ri];
    json jr = {{"agent", row.label}};
    md += "| " + row.label + " |";
    json per_track = json::array();
    for (int t = 0; t < nt; ++t) {
      std::vector<const tasks::SingleTrial*> ts;
      json per_agent = json::array();
      for (int a : row.agents) {
        const tasks::SingleResult& r = res[static_cast<std::size_t>(a * nt + t)];
        std::vector<const tasks::SingleTrial*> mine;
        for (const tasks::SingleTrial& x : r.trials) {
          ts.push_back(&x);
          mine.push_back(&x);
        }
        if (row.agents.size() > 1) {
          json c = CellJson(Summarize(mine));
          c["agent"] = agents[static_cast<std::size_t>(a)].name;
          per_agent.push_back(c);
        }
      }
      const Cell c = Summarize(ts);
      json jc = CellJson(c);
      jc["track"] = track_names[static_cast<std::size_t>(t)];
      if (!per_agent.empty()) jc["per_agent"] = per_agent;
      per_track.push_back(jc);
      std::string ci;
      if (c.trials > 0) {
        const stats::ProportionInterval w = stats::WilsonInterval(c.successes, c.trials);
        jc["success_rate_ci95_wilson"] = {w.low, w.high};
        ci = " [" + Fmt("%.2f", w.low) + ", " + Fmt("%.2f", w.high) + "]";
      }
      md += " " + Fmt("%.2f", jc["success_rate"].get<double>()) + " (" + std::to_string(c.successes) + "/" +
            std::to_string(c.trials) + ")" + ci + " | " +
            (c.successes > 0 ? Fmt("%.1f", c.time_mean) + " ± " + Fmt("%.1f", c.time_sd) : std::string("—")) + " |";
      const Rgb col = colors[t % 4];
      const std::string label = ri == 0 ? track_names[static_cast<std::size_t>(t)] : "";
      success.Scatter(label, {static_cast<double>(ri) + 0.1 * t}, {jc["success_rate"].get<double>()}, col, 6);
      if (c.successes > 0) times.Scatter(label, {static_cast<double>(ri) + 0.1 * t}, {c.time_mean}, col, 6);
    }
    jr["per_track"] = per_track;
    jrows.push_back(jr);
    md += "\n";
  }
  out["rows"] = jrows;
  md += "\nRows (x of the figure): ";
  for (std::size_t ri = 0; ri < rows.size(); ++ri) md += (ri ? "; " : "") + std::to_string(ri) + " " + rows[ri].label;
  md += ". Success: " + std::to_string(sc.laps) +
        " laps without collision within laps x line length / 2 m/s + 10 s, from the same starts for every agent "
        "(±1 m along, ±0.15 m across, ±0.05 rad, standing), [95 % Wilson interval]; time: mean ± SD over the successes. PPO: " +
        std::to_string(sc.ppo_steps) + " steps on the seen map. Paper (seen / unseen): ours 1.0 at 48.5 / 50.8 s, "
        "PPO discrete 0.3 / 0.25 at ~64–67 s, PPO continuous 0.0.\n";
  out["markdown"] = md;
  out["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  success.SetYRange(0.0, 1.05);
  panels.push_back(success);
  panels.push_back(times);
  fs::create_directories(o.run_dir / "figures");
  SavePlots(o.run_dir / "figures" / "single_table1.png", panels, 2, 1200, 480);
  io::WriteJsonAtomic(dir / "report.json", out);
  return out;
}

SingleSummary SingleSummaryOf(const json& r) {
  SingleSummary s;
  for (const json& row : r["rows"]) {
    SingleSummary::Row out;
    out.agent = row["agent"].get<std::string>();
    for (const json& t : row["per_track"]) {
      out.cells.push_back({t["track"].get<std::string>(), t["successes"].get<int>(), t["trials"].get<int>(),
                           t["time_mean_s"].is_number() ? t["time_mean_s"].get<double>() : std::nan("")});
    }
    s.rows.push_back(std::move(out));
  }
  s.wall_s = r["wall_s"].get<double>();
  return s;
}

void PrintSingleSummary(const SingleSummary& s, const StageContext& c, double) {
  for (const SingleSummary::Row& row : s.rows) {
    std::string cells;
    for (const SingleSummary::Cell& t : row.cells) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s%s %d/%d", cells.empty() ? "" : ", ", t.track.c_str(), t.successes, t.trials);
      cells += buf;
      if (std::isfinite(t.time_mean_s)) {
        std::snprintf(buf, sizeof buf, " in %.1f s", t.time_mean_s);
        cells += buf;
      }
    }
    std::fprintf(stderr, "single %s: %s\n", row.agent.c_str(), cells.c_str());
  }
  std::fprintf(stderr, "single: %.1f s; Table 1 in %s/single/report.json and report.md\n", s.wall_s, c.run_dir.c_str());
}

GTOS_STAGE_RUN(single) {
  return StageRunOf<SingleSummary>(
      [](const StageContext& c) {
        VerifyPopulation(c);
        return SingleSummaryOf(RunSingleStage(c));
      },
      PrintSingleSummary);
}

}  // namespace gtos::coord
