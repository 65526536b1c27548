// The single-agent stage (the paper's Table 1, issue 15; `--stages single`): PPO trained on the
// seen track (task kind single.ppo, a trainer's) and the trials of every agent on every track of
// race.tracks (single.trials, the workers'; common/tasks/single_task.h says what a trial is).
//
// Rows: "lattice, no CFR" — the lattice planner at each ego of the fresh subset (P_DPP3, else
// P_DPP1), the trials of all egos pooled (and per ego in report.json); "PPO (discrete)" and
// "PPO (continuous)" — single.ppo_steps steps of PPO at the paper's settings on run.track; and
// "Frenet planner" (the unseen opponent's planner) for reference. Per row and track: success
// rate, 2-lap time mean ± SD over the successes, collisions.
//
// Outputs in run_dir/single: ppo_<mode>/policy.gtospol + summary.json (kept: a rerun with the same
// spec trains nothing), trials.csv (one row per trial), report.json (with the table as Markdown,
// which report.md includes), and figures/single_table1.png.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/config/run_config.h"
#include "coordinator/stage.h"

namespace gtos::coord {

// The stage's summary lines: per agent and track, successes of trials and the mean time.
struct SingleSummary {
  struct Cell {
    std::string track;
    int successes = 0, trials = 0;
    double time_mean_s = 0;  // NaN: no success
  };
  struct Row {
    std::string agent;
    std::vector<Cell> cells;
  };
  std::vector<Row> rows;
  double wall_s = 0;
};

// The paper's Table 1 (Zheng et al.): success rate and 2-lap time per agent, seen / unseen map.
nlohmann::json PaperTable1();

// Runs the stage; returns single/report.json's content. Throws gtos::Error when the population is
// missing or a task fails.
nlohmann::json RunSingleStage(const StageContext& options);
// The summary of that report.
SingleSummary SingleSummaryOf(const nlohmann::json& report);
// Per agent "single A: T s/n in X s, ..." and "single: S s; Table 1 in ...".
void PrintSingleSummary(const SingleSummary& s, const StageContext& c, double wall_s);

}  // namespace gtos::coord
