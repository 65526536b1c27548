// The synthesize stage's common part (population synthesis, issue 5): its config section and
// seed stream. The stage: MO-CMA-ES over planner policies θ, each genome raced against a fixed
// scenario set, every genome archived (P_all), then the sets P_pf, P_no and the k-DPP subsets
// (docs/stages.md#synthesize). Its task kind synthesize.eval (common/tasks/synthesize_task.h)
// runs on workers; its Run is coordinator/synthesize.cc.
#pragma once

#include <cstdint>

namespace gtos::stages {

inline constexpr const char* kSynthesizeKind = "synthesize.eval";
// Scenarios, optimizer, DPP subsets.
inline constexpr std::uint64_t kSynthesizeSeedStream = 5;

// Population synthesis (docs/method.md#population-synthesis): MO-CMA-ES over θ against a fixed
// scenario set.
struct SynthesizeSection {
  int generations = 50;    // optimizer generations, generation 0 = the initial population
  int population = 100;    // genomes per generation (MO-CMA-ES μ)
  int scenarios = 120;     // fixed (opponent θ, track section) scenarios per genome
  double segment_s = 8.0;  // s, one rollout
  // Scenario starts: the ego at a uniform random arc length of the planner line, the opponent
  // on the line ahead (probability 1/2) or behind, at a uniform gap in [gap_min_m, gap_max_m];
  // both start on the line at min(start_speed_mps, line speed there).
  double gap_min_m = 3.0;
  double gap_max_m = 8.0;
  double start_speed_mps = 3.0;
  double tau_max_s = 10.0;  // cap of one LiDAR step's time to collision in f_res
  // Exploration bonus (docs/choices.md#population-synthesis): per rollout, an overtake by the ego
  // adds overtake_agg_bonus ·
  // |f_agg|; a car–car collision of the ego adds crash_agg_bonus · |f_agg| and crash_res_bonus
  // units of restraint (in the objective section's units: one scale of f_res when normalized,
  // one second when raw).
  double overtake_agg_bonus = 0.1;
  double crash_agg_bonus = 0.1;
  double crash_res_bonus = 1.0;
  double sigma0 = 0.2;  // initial MO-CMA-ES step size, in box widths
  // Hypervolume reference in raw V = (f_agg m, f_res s): the worst values counted. The optimizer
  // minimizes (−f_agg, −f_res) in the objective section's units against (−ref_agg_m, −ref_res_s)
  // in the same units.
  double ref_agg_m = -20.0;
  double ref_res_s = 0.0;
  // Sets (docs/method.md#the-sets-and-the-inverse-map): P_no radius (in the objective section's
  // units), two disjoint k-DPP subsets
  // of dpp_size each for the game trees (P_DPP1, P_DPP2), then two more of eval_dpp_size for the
  // head-to-head experiment (P_DPP3 egos, P_DPP4 non-GT opponents: agents the training trees did
  // not use); eval_dpp_size 0: none (the race stage then takes P_DPP1 and P_DPP2).
  double d_near = 0.3;
  int dpp_size = 20;
  int eval_dpp_size = 20;
  bool operator==(const SynthesizeSection&) const = default;
};

}  // namespace gtos::stages
