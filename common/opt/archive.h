// The population archive P_all and the sets drawn from it
// (docs/method.md#the-sets-and-the-inverse-map): every genome ever
// evaluated with its θ, Objective-Space point V = (f_agg, f_res), rates and generation; the
// Pareto front P_pf, the near-optimal set P_no, disjoint k-DPP subsets, and the inverse map
// F⁻¹(V) = the θ of the archived point nearest to V.
//
// Both basis functions are maximized (docs/method.md#population-synthesis: the optimizer minimizes
// (−f_agg, −f_res)), so P_pf is the non-dominated set of −V.
//
// Distance in V (used by P_no and the DPP kernel): Euclidean on V scaled as SetsOptions says:
// raw (metres of progress difference and seconds of time-to-collision), divided by given
// per-axis scales (the run's normalized Objective Space, common/objective/space.h, in which the
// game's actions move V by ±ε too, so d_near and the action step share one metric), or divided
// by each axis's range over P_all (kMinMax). Archive::Nearest is on raw V; the runs' F⁻¹ is
// common/objective/space.h's.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "common/opt/dpp.h"
#include "common/opt/pareto.h"

namespace gtos::opt {

struct GenomeRecord {
  std::int64_t id = -1;        // position in P_all (set by Archive::Add)
  int generation = 0;          // optimizer generation that produced it
  int index = 0;               // task index within the generation
  std::vector<double> theta;   // (n) physical θ, e.g. [γ, w_mc, ..., w_v2]
  Point2 v{0.0, 0.0};          // (f_agg, f_res): mean over the evaluation scenarios
  double crash_rate = 0.0;     // fraction of scenarios with a crash, [0, 1]
  double overtake_rate = 0.0;  // fraction of scenarios with an overtake, [0, 1]
};

class Archive {
 public:
  // Appends r (its id becomes size() − 1) and returns the id. Throws gtos::Error when θ's length
  // differs from the first record's, V or θ is not finite, a rate is outside [0, 1], or
  // (generation, index) is already archived.
  std::int64_t Add(GenomeRecord r);

  const std::vector<GenomeRecord>& records() const { return records_; }
  int size() const { return static_cast<int>(records_.size()); }
  const GenomeRecord& operator[](int id) const { return records_[static_cast<std::size_t>(id)]; }

  // (N x 2): row i = V of record i.
  Eigen::MatrixXd ObjectiveSpace() const;

  // F⁻¹: id of the record whose V is nearest to v (Euclidean in raw V; ties → lowest id),
  // searched over all records or over `candidates` (ids). Throws gtos::Error when empty.
  // O(N), no allocation.
  int Nearest(const Point2& v) const;
  int Nearest(const Point2& v, std::span<const int> candidates) const;

 private:
  std::vector<GenomeRecord> records_;
  std::vector<std::pair<int, int>> keys_;  // sorted (generation, index)
};

enum class VScaling {
  kRaw,     // Euclidean on V as is (default)
  kMinMax,  // each axis divided by its range over P_all (a zero range counts as 1)
  kGiven,   // each axis divided by SetsOptions::scale (the run's normalized Objective Space)
};

struct SetsOptions {
  double d_near = 0.3;            // P_no radius around P_pf points, in scaled V (docs/method.md)
  VScaling scaling = VScaling::kRaw;
  Point2 scale{1.0, 1.0};         // kGiven: V / scale per axis (finite, > 0)
  DppSubsetOptions dpp;           // k = 20 points, count = 2 subsets, σ (0 = median heuristic)
  std::uint64_t seed = 0;         // the DPP draws: Rng(seed)
  void Validate() const;
};

struct PopulationSets {
  std::vector<int> pareto;             // P_pf ids, ascending
  std::vector<int> near_optimal;       // P_no ids ⊇ P_pf, ascending
  std::vector<std::vector<int>> dpp;   // dpp[0] = P_DPP1, dpp[1] = P_DPP2: disjoint ⊆ P_no
};

// Throws gtos::Error when the archive is empty or P_no is too small for the DPP subsets.
PopulationSets ComputeSets(const Archive& archive, const SetsOptions& options);

// V scaled as SetsOptions.scaling (and .scale) say (N x 2).
Eigen::MatrixXd ScaledObjectiveSpace(const Archive& archive, VScaling scaling, const Point2& scale = {1.0, 1.0});

}  // namespace gtos::opt
