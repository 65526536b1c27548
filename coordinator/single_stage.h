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

#include <nlohmann/json.hpp>

#include "common/config/run_config.h"
#include "common/jobs/runtime.h"

namespace gtos::coord {

struct SingleStageOptions {
  std::filesystem::path run_dir;
  std::filesystem::path deploy_dir;
  std::filesystem::path lut_path;
  int workers = 2;                    // threads of the in-process executor (and of PPO's envs)
  jobs::JobExecutor* jobs = nullptr;  // not owned
  std::string run_id = "local";
  bool progress = true;
};

// The paper's Table 1 (Zheng et al.): success rate and 2-lap time per agent, seen / unseen map.
nlohmann::json PaperTable1();

// Runs the stage; returns single/report.json's content. Throws gtos::Error when the population is
// missing or a task fails.
nlohmann::json RunSingleStage(const config::RunConfig& config, const SingleStageOptions& options);

}  // namespace gtos::coord
