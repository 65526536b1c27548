// Multi-objective CMA-ES: the generational (μ+μ)-MO-CMA-ES of Igel, Hansen & Roth,
// "Covariance Matrix Adaptation for Multi-objective Optimization", Evol. Comput. 15(1), 2007,
// for two minimized objectives. Written from the paper's pseudo-code
// (docs/algorithms.md#mo-cma-es).
//
// Why MO-CMA-ES and not CMA-ES on nevergrad's hypervolume scalarization
// (docs/algorithms.md#mo-cma-es):
//  - It is a real multi-objective method: μ elitist (1+1)-CMA-ES individuals, each with its own
//    step size and covariance, selected by non-dominated rank and hypervolume contribution, so
//    the population converges to a spread of Pareto-optimal points (the optimal μ-distribution),
//    not to one scalarized point.
//  - Order independence. nevergrad's scalarized loss depends on the points told before it (the
//    same point scores differently over time), so with results told in any order — a coordinator
//    handing out λ tasks to workers — the run would depend on arrival order. Here a generation's
//    μ offspring are selected only when all results are in, by (rank, contribution, index):
//    bitwise the same run whatever the arrival order, as the coordinator's contract requires.
//  - One generation = μ independent evaluations (one offspring per parent), the batch the
//    coordinator shards; with μ = 100 it is the paper's "generations of 100 genomes".
//  - A published, checkable oracle: Shark's MO-CMA-ES test (μ = 10, ZDT1/ZDT2/DTLZ2, ref (11,11))
//    expects the hypervolume of the optimal μ-distribution, which our tests assert.
//
// Details. Search space: u with x = BoxTransform(u) (the box is required). Parameters per
// individual (λ = 1): p_target = 1/(5 + 1/2), c_p = p_target/(2 + p_target), d = 1 + n/2,
// c_c = 2/(n + 2), c_cov = 2/(n² + 6), p_thresh = 0.44. Success of an offspring: better than its
// parent (Voß et al. 2010, the default) or survival (the 2007 rule), see MoSuccess.
// Selection from the 2μ parents and offspring:
// whole non-dominated fronts while they fit, then the last front is reduced by repeatedly
// removing the point of least exclusive hypervolume contribution within that front, w.r.t.
// reference_point (a point outside the reference box scores minus its distance outside, so it
// goes first and the farther one earlier). Ties: the higher index goes (parents 0..μ−1 before
// offspring μ..2μ−1). The reference point therefore also decides how far the population reaches
// along the front's ends: choose it a little beyond the worst value wanted for each objective.
// (Contributions of +inf for the ends would keep them but stall their step sizes: an end's
// offspring could never beat its parent.) Sampling uses a Cholesky factor of each C.
//
// Ask/tell as in Cmaes (same threading rules): generation 0 evaluates the μ initial points,
// generation g ≥ 1 the μ offspring (offspring k comes from parent k). Results are keyed by
// (generation, index). For GTOS the two objectives are (−f_agg, −f_res).
// Hypervolume tracking: after each generation, the hypervolume (w.r.t. reference_point) of the
// population and of the archive front (the non-dominated set of every point ever evaluated).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/opt/bounds.h"
#include "common/opt/pareto.h"

namespace gtos::opt {

// When an offspring counts as a success for the step-size rule.
enum class MoSuccess {
  // Voß, Hansen & Igel, "Improved step size adaptation for the MO-CMA-ES" (GECCO 2010): the
  // offspring is better than its parent under the selection order (non-dominated rank in the
  // 2μ candidates, then the larger hypervolume contribution within the front). Shark's default.
  kParentBased,
  // Igel, Hansen & Roth 2007: the offspring survives selection.
  kPopulationBased,
};

struct MoCmaesOptions {
  std::vector<double> lower, upper;  // the box (n each), required
  int mu = 100;                      // population = offspring per generation, >= 2
  double sigma0 = 0.2;               // initial step size in box widths, (0, 1]
  // Initial population (physical, inside the box): empty → μ points uniform in the box; else
  // exactly μ points.
  std::vector<std::vector<double>> initial_points;
  std::uint64_t seed = 0;
  Point2 reference_point{0.0, 0.0};  // for the tracked hypervolumes; finite
  MoSuccess success = MoSuccess::kParentBased;

  void Validate() const;  // throws gtos::Error naming the field
};

// After generation g (its results all told).
struct MoGenerationRecord {
  int generation = 0;
  std::int64_t evaluations = 0;       // total so far
  double population_hypervolume = 0;  // the μ survivors
  double archive_hypervolume = 0;     // every point evaluated so far
  int archive_front_size = 0;
};

class MoCmaes {
 public:
  explicit MoCmaes(const MoCmaesOptions& options);

  const MoCmaesOptions& options() const { return options_; }
  int dimension() const { return n_; }
  int batch_size() const { return options_.mu; }
  int generation() const { return generation_; }
  std::int64_t evaluations() const { return evaluations_; }

  // Candidate `index` ∈ [0, μ) of the current generation, physical (n).
  Eigen::VectorXd Candidate(int index) const;
  void Candidate(int index, std::span<double> x) const;
  bool told(int index) const;
  int pending() const { return pending_; }

  // Records the two minimized objectives of (generation, index). Returns true when this
  // completed the generation (selection and adaptation done, next batch sampled). Throws
  // gtos::Error for another generation, an index outside [0, μ), a second result, or a
  // non-finite objective (report a failure as a finite penalty).
  bool Tell(int generation, int index, const Point2& f);
  // Replaces the reference point before the first generation completes (when the objectives'
  // units are fixed by generation 0's own results, as the normalized Objective Space's are).
  // Throws gtos::Error after that, or for a non-finite point.
  void SetReferencePoint(const Point2& reference);

  // The current population (after the last completed generation; empty before it): physical
  // points (μ x n), objectives (μ x 2), step sizes (μ).
  Eigen::MatrixXd PopulationPoints() const;
  Eigen::MatrixXd PopulationObjectives() const;
  std::vector<double> PopulationSigmas() const;
  // Non-dominated points among all evaluated objective vectors, ascending f_1.
  const std::vector<Point2>& archive_front() const { return archive_front_; }
  const std::vector<MoGenerationRecord>& history() const { return history_; }

  std::string SaveState() const;
  static MoCmaes RestoreState(const std::string& json);

 private:
  struct Individual {
    Eigen::VectorXd u;       // search point (n)
    Point2 f{0.0, 0.0};
    double p_succ = 0, sigma = 0;
    Eigen::VectorXd pc;      // (n)
    Eigen::MatrixXd c;       // (n x n)
    Eigen::MatrixXd a;       // lower Cholesky factor of c (derived)
    Eigen::VectorXd step;    // offspring only: (u − u_parent)/σ_parent (derived)
  };

  MoCmaes() = default;
  void InitDerived();
  void SampleGeneration();
  void Complete();
  void Factor(Individual* ind) const;
  void UpdateStepSize(Individual* ind, double success) const;
  void UpdateCovariance(Individual* ind) const;
  void AddToArchiveFront(const Point2& f);
  void Record();

  MoCmaesOptions options_;
  std::vector<BoxTransform> box_;  // exactly 1
  int n_ = 0;
  double p_target_ = 0, c_p_ = 0, d_ = 0, c_c_ = 0, c_cov_ = 0;

  int generation_ = 0;
  std::int64_t evaluations_ = 0;
  std::vector<Individual> parents_;    // μ (empty during generation 0)
  std::vector<Individual> offspring_;  // the batch being evaluated (μ)
  std::vector<char> told_;
  int pending_ = 0;
  std::vector<Point2> archive_front_;
  std::vector<MoGenerationRecord> history_;
};

}  // namespace gtos::opt
