#include "coordinator/stages.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/core/error.h"
#include "common/io/atomic_file.h"
#include "common/io/hash_manifest.h"
#include "common/io/json_file.h"
#include "common/report/tables.h"
#include "coordinator/enumerate.h"
#include "coordinator/race_stage.h"
#include "coordinator/single_stage.h"
#include "coordinator/synthesize.h"
#include "coordinator/train_stage.h"

namespace gtos::coord {
namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// What every stage's options share; the stages that build a track model also take the rest.
template <class O>
O Common(const StageContext& c) {
  O o;
  o.run_dir = c.run_dir;
  o.progress = c.progress;
  o.jobs = c.jobs;
  o.run_id = c.run_id;
  return o;
}
template <class O>
O WithTrack(const StageContext& c) {
  O o = Common<O>(c);
  o.deploy_dir = c.deploy_dir;
  o.lut_path = c.lut_path;
  o.workers = c.workers;
  return o;
}

void Synthesize(const StageContext& c) {
  const auto t0 = Clock::now();
  const SynthesisSummary s = RunSynthesis(*c.config, WithTrack<SynthesisOptions>(c));
  std::string dpp;
  for (int d : s.dpp_sizes) dpp += (dpp.empty() ? "" : ", ") + std::to_string(d);
  std::fprintf(stderr,
               "synthesize: %d generations (%d in this call) in %.1f s on %d workers; P_all %d, P_pf %d, "
               "P_no %d, DPP [%s]; outputs in %s\n",
               s.generations_done, s.generations_run, Since(t0), c.workers, s.p_all, s.p_pf, s.p_no, dpp.c_str(),
               c.run_dir.c_str());
}

// The run's population.csv, checked against the SHA-256 the synthesize stage recorded before a
// later stage uses it (common/io/hash_manifest.h).
void VerifyPopulation(const StageContext& c) {
  io::VerifyFileHash(c.run_dir, "population.csv",
                     "rerun --stages synthesize (it rewrites the file from synthesize/state.json)");
}

void Enumerate(const StageContext& c) {
  VerifyPopulation(c);
  const EnumerationSummary s = RunEnumeration(*c.config, WithTrack<EnumerationOptions>(c));
  std::fprintf(stderr,
               "enumerate: %d trees, %lld games, %lld segments simulated (full replay: %lld), NashConv mean "
               "%.2e max %.2e m, %lld dataset rows, %.1f s (%.1f games/s); outputs in %s/dataset\n",
               s.trees, static_cast<long long>(s.games), static_cast<long long>(s.segments_simulated),
               static_cast<long long>(s.segments_naive), s.mean_nash_conv, s.max_nash_conv,
               static_cast<long long>(s.dataset_rows), s.seconds,
               s.seconds > 0 ? static_cast<double>(s.games) / s.seconds : 0.0, c.run_dir.c_str());
}

void Train(const StageContext& c) {
  TrainStageOptions o = Common<TrainStageOptions>(c);
  o.threads = c.train_threads;
  const auto t0 = Clock::now();
  const nlohmann::json m = RunTrainStage(*c.config, o);
  const nlohmann::json v = m.value("validation", nlohmann::json::object());
  const nlohmann::json b = m.value("baselines", nlohmann::json::object());
  auto agreement = [](const nlohmann::json& j) { return j.value("argmax_agreement", -1.0); };
  std::fprintf(stderr,
               "train: %.1f s; held-out argmax agreement %.3f (constant per action %.3f, random %.3f), L1 %.4f "
               "m; model in %s/model\n",
               Since(t0), agreement(v), agreement(b.value("constant_per_action", nlohmann::json::object())),
               agreement(b.value("uniform_random", nlohmann::json::object())), v.value("l1_m", -1.0),
               c.run_dir.c_str());
}

void Race(const StageContext& c) {
  VerifyPopulation(c);
  RaceStageOptions o = WithTrack<RaceStageOptions>(c);
  o.model = c.model;
  o.track = c.race_track;
  const nlohmann::json all = RunRaceStage(*c.config, o);
  for (const nlohmann::json& r : all["tracks"]) {
    for (const auto& [kind, k] : r["per_opponent_kind"].items()) {
      const nlohmann::json& t = k["win_ttest_over_variants"];
      const nlohmann::json& gt = k["gt_win_rate_by_variant"];
      const nlohmann::json& ng = k["non_gt_win_rate_by_variant"];
      auto num = [](const nlohmann::json& j, const char* key) {
        return j.is_object() && j[key].is_number() ? j[key].get<double>() : std::nan("");
      };
      std::fprintf(stderr,
                   "race %s vs %s: %d starts, %d ego variants; win rate GT %.3f ± %.3f, non-GT %.3f ± %.3f "
                   "(Δ %+.3f, paired t-test over variants p = %.3g); θ differs in %.0f %% of starts, the outcome in "
                   "%.0f %%; collisions GT %.3f, non-GT %.3f\n",
                   r["track"].get<std::string>().c_str(), kind.c_str(), k["games"].get<int>(),
                   k["ego_variants"].get<int>(), num(gt, "mean"), num(gt, "sd"), num(ng, "mean"), num(ng, "sd"),
                   num(t, "mean_diff"), num(t, "p_two_sided"), 100 * k["theta_differs_rate"].get<double>(),
                   100 * k["outcome_differs_rate"].get<double>(), k["gt_collision_rate"].get<double>(),
                   k["non_gt_collision_rate"].get<double>());
    }
    std::fprintf(stderr, "race (%s): %d races in %.1f s; outputs in %s/%s and %s/figures\n",
                 r["track"].get<std::string>().c_str(), r["races"].get<int>(), r["wall_s"].get<double>(),
                 c.run_dir.c_str(), r["folder"].get<std::string>().c_str(), c.run_dir.c_str());
  }
}

void Single(const StageContext& c) {
  VerifyPopulation(c);
  SingleStageOptions o = WithTrack<SingleStageOptions>(c);
  const nlohmann::json r = RunSingleStage(*c.config, o);
  for (const nlohmann::json& row : r["rows"]) {
    std::string cells;
    for (const nlohmann::json& t : row["per_track"]) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s%s %d/%d", cells.empty() ? "" : ", ", t["track"].get<std::string>().c_str(),
                    t["successes"].get<int>(), t["trials"].get<int>());
      cells += buf;
      if (t["time_mean_s"].is_number()) {
        std::snprintf(buf, sizeof buf, " in %.1f s", t["time_mean_s"].get<double>());
        cells += buf;
      }
    }
    std::fprintf(stderr, "single %s: %s\n", row["agent"].get<std::string>().c_str(), cells.c_str());
  }
  std::fprintf(stderr, "single: %.1f s; Table 1 in %s/single/report.json and report.md\n", r["wall_s"].get<double>(),
               c.run_dir.c_str());
}

}  // namespace

const std::vector<Stage>& Stages() {
  static const std::vector<Stage> stages = {
      {"synthesize", "MO-CMA-ES over planner policies; population.csv, P_pf, P_no, DPP subsets", Synthesize},
      {"enumerate", "every game of every P_DPP1 x P_DPP2 pair, CFR, the regret dataset", Enumerate},
      {"train", "the regret MLP on the dataset (a gtos-trainer with --executor dds)", Train},
      {"race", "GT vs non-GT ego head-to-head, win rates and paired t-tests", Race},
      {"single", "Table 1: each agent alone (lattice without CFR, PPO, Frenet), success rate and 2-lap time", Single},
  };
  return stages;
}

void RunStage(const Stage& stage, const StageContext& c) {
  const auto t0 = Clock::now();
  stage.run(c);
  const double wall = Since(t0);
  // RUN_DIR/stage_times.json: the wall time of each stage's last completed call (a resumed stage
  // counts only its own call), for report.md's stage table.
  const std::filesystem::path f = c.run_dir / "stage_times.json";
  std::error_code ec;
  nlohmann::json times = nlohmann::json::object();
  if (std::filesystem::exists(f, ec)) {
    times = io::ReadJsonFile(f, "stage times");
    if (!times.is_object()) throw Error(f.string() + ": not a JSON object; delete it (it is rewritten by every stage)");
  }
  times[stage.name] = {{"wall_s", wall}, {"workers", c.workers}, {"executor", c.jobs != nullptr ? "dds" : "local"}};
  io::WriteJsonAtomic(f, times);
  if (stage.name == "race" || stage.name == "single") {
    report::WriteRunReport(c.run_dir);
    std::fprintf(stderr, "report: %s/report.md and report.json (Tables 1 and 2 laid out as the paper's)\n",
                 c.run_dir.c_str());
  }
}

std::string DefaultStages() {
  std::string out;
  for (const Stage& s : Stages()) out += (out.empty() ? "" : ",") + s.name;
  return out;
}

std::vector<const Stage*> ParseStages(const std::string& list) {
  std::vector<const Stage*> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const Stage* found = nullptr;
    for (const Stage& s : Stages()) {
      if (s.name == item) found = &s;
    }
    if (found == nullptr) {
      throw Error("--stages: unknown stage '" + item.substr(0, 100) + "' (known: " + DefaultStages() + ")");
    }
    out.push_back(found);
  }
  if (out.empty()) throw Error("--stages: give at least one stage (known: " + DefaultStages() + ")");
  return out;
}

}  // namespace gtos::coord
