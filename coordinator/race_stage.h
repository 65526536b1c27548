// The race stage (docs/method.md#the-experiments, Table 2; `--stages race`): head-to-head online
// races of the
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
#include "coordinator/stage.h"

namespace gtos::coord {

// The stage's summary lines: per track and opponent kind, the figures of its report.json.
struct RaceSummary {
  struct Kind {
    std::string kind;
    int games = 0, ego_variants = 0;
    double gt_mean = 0, gt_sd = 0, non_gt_mean = 0, non_gt_sd = 0;  // win rates over variants (NaN: none)
    double mean_diff = 0, p = 0;                                     // paired t-test over variants
    double theta_differs_rate = 0, outcome_differs_rate = 0, gt_collision_rate = 0, non_gt_collision_rate = 0;
  };
  struct Track {
    std::string track, folder;
    int races = 0;
    double wall_s = 0;
    std::vector<Kind> kinds;
  };
  std::vector<Track> tracks;
};

// "race", or "race_<track name>" for another track than the run's: the output folder, the figures'
// prefix and the job's stage name.
std::string RaceStageFolder(const config::RunConfig& config, const std::string& track);
// The tracks raced: options.race_track when given, else race.tracks (run.track when empty).
std::vector<std::string> RaceStageTracks(const config::RunConfig& config, const StageContext& options);

// Races on every track; returns {"tracks": [each track's report.json, with its "folder"]}.
// Throws gtos::Error when the population or model is missing.
// The model: options.model, else run_dir/model/regret_mlp.gtosnn.
nlohmann::json RunRaceStage(const StageContext& options);
// The summary of those reports.
RaceSummary RaceSummaryOf(const nlohmann::json& reports);
// Per track and opponent kind "race T vs K: ..." and per track "race (T): N races in S s; outputs in ...".
void PrintRaceSummary(const RaceSummary& s, const StageContext& c, double wall_s);

}  // namespace gtos::coord
