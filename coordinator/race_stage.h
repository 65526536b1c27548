// The race stage (DESIGN §2, Table 2; `--stages race`): head-to-head online races of the
// game-theoretic ego (common/objective/online_racer.h, with the run's model) against the non-GT ego
// (its start policy kept), each against the same opponents from the same starts, with win rates
// and a paired t-test per opponent kind.
//
// Races: every start of common/tasks/race_task.h (opponent kinds × ego variants × opponent
// variants × sides × start lines), one task each: the GT ego's race and the non-GT ego's race
// from the same snapshot (LiDAR seeds included).
//
// Inputs: population.csv, model/regret_mlp.gtosnn (the train stage's). Outputs:
//   race/games.csv       one row per task: kind, i, j, side, line, both races' gap, win, collision
//   race/report.json     per opponent kind: games, win rates, the paired t-test (GT − non-GT on
//                        the win indicator; scipy.stats.ttest_rel semantics), mean gaps,
//                        collision rates, the GT ego's action counts
//   figures/race_win_rates.png, figures/race_decisions.png (GT decisions as paths in V)
// Outputs are byte-identical for any number of threads or workers (tasks are pure functions).
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "common/config/run_config.h"
#include "common/jobs/runtime.h"

namespace gtos::coord {

struct RaceStageOptions {
  std::filesystem::path run_dir;
  std::filesystem::path deploy_dir;
  std::filesystem::path lut_path;     // empty: SpiralLut::DefaultPath()
  std::filesystem::path model;        // empty: run_dir/model/regret_mlp.gtosnn
  std::string track;                  // empty: run.track; else races on this track (name or folder):
                                      // an unseen-map experiment, outputs in race_<name>/
  int workers = 2;                    // threads of the in-process executor (when `jobs` is null)
  jobs::JobExecutor* jobs = nullptr;  // not owned: runs the tasks as job "<run_id>/race/0"
  std::string run_id = "local";
  bool progress = true;
};

// "race", or "race_<track name>" for another track than the run's: the output folder, the figures'
// prefix and the job's stage name.
std::string RaceStageFolder(const config::RunConfig& config, const RaceStageOptions& options);

// Returns report.json's content. Throws gtos::Error when the population or model is missing.
nlohmann::json RunRaceStage(const config::RunConfig& config, const RaceStageOptions& options);

}  // namespace gtos::coord
