// (μ/μ_w, λ)-CMA-ES after Hansen, "The CMA Evolution Strategy: A Tutorial" (arXiv:1604.00772,
// 2016), Table 1 defaults with positive recombination weights only (no active update), h_σ
// stalling of p_c, and a lazy eigendecomposition. Written from the tutorial's formulas.
//
// Ask/tell for distributed evaluation: each generation is a batch of λ tasks keyed by
// (generation, index). A coordinator (a loop, a thread pool, DDS workers) reads Candidate(i)
// for every i, evaluates them anywhere, and calls Tell(generation, i, f) in any order; when the
// λ-th result arrives the distribution is updated and the next batch is sampled. The update
// ranks by (f, index), so the outcome does not depend on arrival order. A generation's samples
// are drawn from Rng(DeriveSeed(seed, generation)): no generator state is carried between
// generations, and SaveState()/RestoreState() (JSON, doubles as hex floats) resume a run —
// also in the middle of a generation, with some results told — bitwise identically.
//
// Threads: the const accessors (Candidate, told, ...) may run concurrently with each other;
// Tell mutates and must be serialized (e.g. one coordinator thread receiving results from a
// pool or from DDS). Results should be persisted by (generation, index) before Tell so that a
// restarted coordinator can restore the state and re-tell them.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/opt/bounds.h"

namespace gtos::opt {

// Strategy parameters, tutorial Table 1 (c_μ with the "+1/4" of pycma's rankmu_offset).
struct CmaesParameters {
  int n = 0, lambda = 0, mu = 0;
  Eigen::VectorXd weights;  // (μ), positive, Σ = 1, decreasing
  double mueff = 0, cc = 0, cs = 0, c1 = 0, cmu = 0, damps = 0;
  double chi_n = 0;         // E‖N(0, I)‖ ≈ √n (1 − 1/(4n) + 1/(21n²))

  // lambda = 0: the default 4 + ⌊3 ln n⌋. Throws gtos::Error for n < 1 or lambda in [1, 3].
  static CmaesParameters Defaults(int n, int lambda = 0);
};

struct CmaesOptions {
  std::vector<double> x0;       // (n) initial mean, physical coordinates (inside the box if any)
  double sigma0 = 0.3;          // initial step size in the search space (box-normalized if bounded)
  int lambda = 0;               // 0 → 4 + ⌊3 ln n⌋
  std::uint64_t seed = 0;
  // Optional box: empty = unbounded. Otherwise the search runs on u with x = BoxTransform(u).
  std::vector<double> lower, upper;
  double tol_x = 1e-12;         // stop: σ · max_i √C_ii < tol_x
  double max_condition = 1e14;  // stop: cond(C) > max_condition

  void Validate() const;  // throws gtos::Error naming the field
};

enum class CmaesStop { kNone, kTolX, kConditionCov };

class Cmaes {
 public:
  explicit Cmaes(const CmaesOptions& options);

  const CmaesOptions& options() const { return options_; }
  const CmaesParameters& parameters() const { return params_; }
  int dimension() const { return params_.n; }
  int lambda() const { return params_.lambda; }
  int generation() const { return generation_; }           // the batch being evaluated
  std::int64_t evaluations() const { return evaluations_; }  // results of completed generations

  // Candidate `index` ∈ [0, λ) of the current generation in physical coordinates (n); stable
  // until the generation completes. The span form writes into caller memory (no allocation).
  Eigen::VectorXd Candidate(int index) const;
  void Candidate(int index, std::span<double> x) const;
  // Search-space points of the current generation, (n x λ), column = index.
  const Eigen::MatrixXd& search_points() const { return u_; }
  bool told(int index) const;
  int pending() const { return pending_; }

  // Records f (minimized) for (generation, index). Returns true when this completed the
  // generation (the distribution was updated and generation() advanced). Throws gtos::Error for
  // another generation (a stale or early result), an index outside [0, λ), a second result for
  // the same index, or f = NaN (+inf is allowed: worst rank).
  bool Tell(int generation, int index, double f);
  // All λ results of the current generation at once, in index order.
  void TellAll(std::span<const double> f);

  Eigen::VectorXd mean() const;  // physical coordinates
  const Eigen::VectorXd& search_mean() const { return m_; }
  double sigma() const { return sigma_; }
  const Eigen::MatrixXd& covariance() const { return c_; }
  double best_f() const { return best_f_; }
  Eigen::VectorXd best_x() const;  // physical; empty before the first completed generation
  CmaesStop stop() const { return stop_; }

  // Full state as JSON text (options, distribution, generation, results told so far).
  std::string SaveState() const;
  // Throws gtos::Error when the text is not a state written by SaveState().
  static Cmaes RestoreState(const std::string& json);

 private:
  Cmaes() = default;
  void InitDerived();
  void SampleGeneration();
  void Update();
  void Decompose();
  Eigen::VectorXd ToPhysical(const Eigen::VectorXd& u) const;

  CmaesOptions options_;
  CmaesParameters params_;
  std::vector<BoxTransform> box_;  // 0 or 1 entries

  // Distribution (search space).
  Eigen::VectorXd m_, pc_, ps_, d_;  // d_: √eigenvalues of C
  Eigen::MatrixXd c_, b_;            // C = B diag(d²) Bᵀ
  double sigma_ = 0;
  int generation_ = 0;
  std::int64_t evaluations_ = 0, eigen_evaluations_ = 0;
  CmaesStop stop_ = CmaesStop::kNone;
  double best_f_ = 0;
  Eigen::VectorXd best_u_;

  // Current generation: z ~ N(0, I), y = B D z, u = m + σ y (each n x λ); results by index.
  Eigen::MatrixXd z_, y_, u_;
  std::vector<double> f_;
  std::vector<char> told_;
  int pending_ = 0;
};

}  // namespace gtos::opt
