// population.csv (docs/stages.md#synthesize): every genome the population synthesis evaluated
// (P_all) with its θ,
// its V = (f_agg, f_res), crash and overtake rates and the set flags P_pf, P_no, P_DPP1, P_DPP2.
// One writer and one reader; the reader finds columns by their header names, so a file with the
// columns in another order, or with extra columns, reads the same.
//
//   id,generation,index,gamma,w_mc,...,w_v2,f_agg_m,f_res_s,crash_rate,overtake_rate,p_pf,p_no,p_dpp1,p_dpp2
//   [,p_dpp3,p_dpp4]
// V is raw (metres, seconds); the run's units and scale are in objective_space.json (space.h).
//
// Numbers are written with 17 significant digits: the reader gets the writer's doubles back.
#pragma once

#include <filesystem>
#include <vector>

#include "common/opt/archive.h"

namespace gtos::objective {

struct Population {
  opt::Archive archive;              // P_all, by id (row order)
  std::vector<int> pareto;           // ids of P_pf
  std::vector<int> near_optimal;     // ids of P_no
  std::vector<int> dpp1, dpp2;       // ids of P_DPP1, P_DPP2 (the game trees' pairs)
  std::vector<int> dpp3, dpp4;       // ids of P_DPP3, P_DPP4 (the head-to-head egos and non-GT
                                     // opponents; empty when the run drew none)
};

// Atomic write (common/io/atomic_file.h).
void WritePopulationCsv(const std::filesystem::path& path, const opt::Archive& archive, const opt::PopulationSets& sets);

// Throws gtos::Error naming the file when it is missing, malformed (a missing column, a θ outside
// the planner's box, an id out of order, a flag other than 0/1) or has no DPP flags.
Population ReadPopulation(const std::filesystem::path& csv);

}  // namespace gtos::objective
