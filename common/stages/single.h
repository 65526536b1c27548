// The single stage's common part (the paper's Table 1, issue 15): its config section, seed stream
// and report section. The stage: every agent drives laps alone from the same slightly different
// starts on every map of race.tracks (docs/stages.md#single). Its task kinds: single.trials
// (common/tasks/single_task.h, workers) and single.ppo (common/tasks/ppo_task.h, the trainer);
// its Run is coordinator/single_stage.cc.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace gtos::stages {

inline constexpr const char* kSingleTrialsKind = "single.trials";
inline constexpr const char* kSinglePpoKind = "single.ppo";
// Table 1: trial starts, PPO seeds.
inline constexpr std::uint64_t kSingleSeedStream = 9;

// Table 1 (the single-agent comparison, issue 15; `--stages single`): every agent drives `laps`
// laps alone from `trials` slightly different starts on every track of race.tracks. The agents:
// the lattice planner at each ego of the fresh subset (P_DPP3, else P_DPP1; the first `egos`,
// 0: all) without CFR, PPO in each mode of ppo_modes trained on run.track for ppo_steps steps
// (the paper: 1 M), and the Frenet-frame planner (the unseen opponent's) for reference.
struct SingleSection {
  int trials = 20;
  int laps = 2;
  int egos = 0;
  int ppo_steps = 1000000;
  std::string ppo_modes = "discrete,continuous";
  bool operator==(const SingleSection&) const = default;
};

// The PPO modes of single.ppo_modes in order ("discrete", "continuous"); throws for another.
std::vector<std::string> SinglePpoModes(const SingleSection& single);

}  // namespace gtos::stages
