// The game-tree stage (issue 6): for every pair (V_ego in P_DPP1, V_opp in P_DPP2) of the
// population written by the synthesize stage, enumerate every joint action sequence of the
// m-segment game on the racing simulator (prefix sharing: each decision node's segment is
// simulated once and branched from its snapshot), solve each tree with CFR to convergence
// (exact NashConv), and write the regret dataset.
//
// Inputs: population.csv in the run directory (theta, V and the P_DPP1 / P_DPP2 flags).
// Outputs:
//   dataset/regret_*.npy + regret_dataset.json   (common/game/dataset.h; atomic, sidecar last)
//   enumerate/report.json   games, segments simulated vs full replay, NashConv per tree, games/s
// Work is split into tasks of one subtree below a first joint action (J = 4k^2 per tree,
// common/tasks/enumerate_task.h); a task is a pure function of (config, pair, first joint
// action), merged by index: the outputs are byte-identical for any number of threads or workers.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "common/config/run_config.h"
#include "coordinator/stage.h"

namespace gtos::coord {

struct EnumerationSummary {
  int trees = 0;
  std::int64_t games = 0;
  std::int64_t segments_simulated = 0;
  std::int64_t segments_naive = 0;  // what replaying every game from the start would cost
  double mean_nash_conv = 0.0, max_nash_conv = 0.0;  // metres
  double seconds = 0.0;
  std::int64_t dataset_rows = 0;
};

// Runs the stage as job "<run_id>/enumerate/0".
EnumerationSummary RunEnumeration(const StageContext& options);
// "enumerate: N trees, G games, ... ; outputs in DIR/dataset".
void PrintEnumerationSummary(const EnumerationSummary& s, const StageContext& c, double wall_s);

}  // namespace gtos::coord
