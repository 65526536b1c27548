// The race stage (DESIGN §2, Table 2; `--stages race`): head-to-head online races of the
// game-theoretic ego (common/objective/online_racer.h, with the run's model) against the non-GT ego
// (its start policy kept), each against the same opponents from the same starts, with win rates
// and a paired t-test per opponent kind.
//
// Races: every start of common/tasks/race_task.h (opponent kinds × ego variants × opponent
// variants × sides × start lines) on every track of race.tracks, one task each: the GT ego's race
// and the non-GT ego's race from the same snapshot (LiDAR seeds included). Each race plays
// race.decisions + 1 segments; the outcome is also reported after the offline tree's m − 1.
//
// Statistics (the paper's): per ego variant, its win rate over its starts; mean ± SD over the
// variants; the paired t-test of GT against non-GT over the variants (n = variants) with Δμ and
// its 95 % CI. Per start (secondary): the paired t-test over starts. And how often a decision
// mattered at all: the share of starts where the GT ego drove another planner than the non-GT
// ego, and where the outcome (win/loss) differs.
//
// Outputs per track (race/ for run.track, race_<track>/ for another):
//   games.csv     one row per start: kind, i, j, side, line, both races' gap, win and collision
//                 (and the control ego's gap and win: race.control_action at every decision)
//                 after race.decisions, the GT actions, the same after m − 1 decisions, θ differs
//   report.json   the statistics per opponent kind (and by_decisions for both cuts)
//   figures/<folder>_win_rates.png (mean ± SD over variants), figures/<folder>_decisions.png
//   (Fig. 5 of the paper: GT ego V paths and the located opponents in the Objective Space),
//   figures/<folder>_decision_effect.png (Fig. 4: the first start the GT ego wins and the non-GT
//   ego loses, replayed: both egos' paths and the opponents' around the first decision)
// Outputs are byte-identical for any number of threads or workers (tasks are pure functions).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/config/run_config.h"
#include "common/jobs/runtime.h"

namespace gtos::coord {

struct RaceStageOptions {
  std::filesystem::path run_dir;
  std::filesystem::path deploy_dir;
  std::filesystem::path lut_path;     // empty: SpiralLut::DefaultPath()
  std::filesystem::path model;        // empty: run_dir/model/regret_mlp.gtosnn
  std::string track;                  // empty: race.tracks; else races on this track only (name or
                                      // folder): a track other than run.track is an unseen map
  int workers = 2;                    // threads of the in-process executor (when `jobs` is null)
  jobs::JobExecutor* jobs = nullptr;  // not owned: runs the tasks as job "<run_id>/race/0"
  std::string run_id = "local";
  bool progress = true;
};

// "race", or "race_<track name>" for another track than the run's: the output folder, the figures'
// prefix and the job's stage name.
std::string RaceStageFolder(const config::RunConfig& config, const std::string& track);
// The tracks raced: options.track when given, else race.tracks (run.track when empty).
std::vector<std::string> RaceStageTracks(const config::RunConfig& config, const RaceStageOptions& options);

// Races on every track; returns {"tracks": [each track's report.json, with its "folder"]}.
// Throws gtos::Error when the population or model is missing.
nlohmann::json RunRaceStage(const config::RunConfig& config, const RaceStageOptions& options);

}  // namespace gtos::coord
