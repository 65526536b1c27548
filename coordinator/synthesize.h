// The population-synthesis stage (issue 5): MO-CMA-ES over θ, one generation = one batch of
// EvalTasks, every genome archived (P_all), then the sets P_pf, P_no, P_DPP1, P_DPP2.
//
// Run directory (docs/stages.md#the-run-directory):
//   config.yaml, config.sha256        the effective config (run_dir.h: PrepareRunDir)
//   synthesize/state.json             after each generation, atomically: optimizer state and
//                                      archive (exact hex floats), so a killed run resumes at the
//                                      last finished generation and ends with identical outputs
//   synthesize/summary.json           per generation: mean/best V, rates, hypervolumes; set sizes
//   population.csv                    P_all: id, generation, index, θ, V, rates, set flags
//   figures/cmaes_progress.png        objectives, crash and overtake rates, hypervolume per generation
//   figures/objective_space.png       P_all, P_no, P_pf and the DPP subsets in V
// Every output is a deterministic function of the config: the same bytes for any number of
// workers and across resumes.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "common/config/run_config.h"
#include "coordinator/stage.h"

namespace gtos::coord {

struct GenerationStats {
  int generation = 0;
  double mean_f_agg = 0, mean_f_res = 0, best_f_agg = 0, best_f_res = 0;  // m, s
  double crash_rate = 0, overtake_rate = 0;  // means over the generation's genomes
  double archive_hypervolume = 0;            // of the front of P_all, m·s, w.r.t. the reference
  double population_hypervolume = 0;
};

struct SynthesisSummary {
  bool finished = false;       // all configured generations done and outputs written
  int generations_done = 0;
  int generations_run = 0;     // in this call
  std::vector<GenerationStats> history;
  int p_all = 0, p_pf = 0, p_no = 0;
  std::vector<int> dpp_sizes;
};

// Runs the stage (the generations not yet done, at most max_generations of them in this call when
// >= 0: tests), each generation as job "<run_id>/synthesize/g<n>".
SynthesisSummary RunSynthesis(const StageContext& options, int max_generations = -1);
// "synthesize: N generations (M in this call) in T s on W workers; P_all ..., DPP [...]; outputs in DIR".
void PrintSynthesisSummary(const SynthesisSummary& s, const StageContext& c, double wall_s);

// The run's population.csv, checked against the SHA-256 this stage recorded, before a later stage
// uses it (common/io/hash_manifest.h).
void VerifyPopulation(const StageContext& c);

}  // namespace gtos::coord
