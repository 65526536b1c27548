// The enumerate stage's common part (game trees, CFR and the regret dataset, issue 6): its config
// section and seed stream. The stage: every pair of P_DPP1 x P_DPP2 plays every joint action
// sequence of the m-segment game on the simulator, each tree is solved with CFR, and the regret
// dataset is written (docs/stages.md#enumerate). Its task kind enumerate.subtree
// (common/tasks/enumerate_task.h) runs on workers; its Run is coordinator/enumerate.cc.
#pragma once

#include <cstdint>
#include <string>

namespace gtos::config {
struct RunConfig;
}  // namespace gtos::config

namespace gtos::stages {

inline constexpr const char* kEnumerateKind = "enumerate.subtree";
// The trees' starts.
inline constexpr std::uint64_t kEnumerateSeedStream = 6;

// Game-tree enumeration (docs/method.md#enumeration-and-cfr, issue 6): every pair of P_DPP1 x
// P_DPP2 plays every joint
// action sequence of an m-segment game; CFR on each tree; the regret dataset.
struct EnumerateSection {
  int segments = 4;           // m (m - 1 simultaneous decisions)
  double step = 1.0;          // epsilon: an action moves V by +-step on one axis (raw V units)
  double horizon_s = 32.0;    // T: seconds per game (T/m per segment)
  double lidar_hz = 40.0;     // f_res LiDAR rate inside the segments
  double gap_m = 4.0;         // start: the second car this far ahead on the planner line
  double start_speed_mps = 3.0;
  // Where the trees start on the planner line: "random" (a uniform arc length per pair) or
  // "fixed" (every pair at start_s_m, the race start); which car leads is drawn per pair.
  std::string start = "random";
  double start_s_m = 0.0;
  int cfr_plus = 1;           // 1: CFR+, 0: vanilla CFR
  int max_iterations = 10000; // CFR iterations per tree at most
  double target_nash_conv = 1e-3;  // m: stop CFR at this NashConv of the average policy
  int max_pairs = 0;          // 0: all |P_DPP1| x |P_DPP2| pairs; else the first max_pairs
  // The regret model's input (common/game/features.h): paper (V histories of both players with
  // masks, the candidate action and the opponent's previous action one-hot: 40 at m = 4, k = 2)
  // or race_gap (the opponent's previous action replaced by the gap after each played segment).
  std::string features = "paper";
  bool operator==(const EnumerateSection&) const = default;
};

// Estimated bytes of the regret dataset the stage writes for a config: trees x 8 (16^(m-1) - 1)
// / 15 rows x 300 B; trees = synthesize.dpp_size^2 (or max_pairs), m = enumerate.segments (the
// train stage counts it too).
double DatasetBytes(const config::RunConfig& config);

}  // namespace gtos::stages
