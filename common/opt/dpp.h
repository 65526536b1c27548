// k-DPP exact sampling (Kulesza & Taskar, "Determinantal Point Processes for Machine Learning",
// FnT-ML 2012, Alg. 8 for the eigenvector phase, Alg. 1 for the projection phase), written from
// the paper. Used to draw diverse, disjoint subsets P_DPP1, P_DPP2 of the near-optimal set in the
// Objective Space (docs/method.md#the-sets-and-the-inverse-map).
//
// L-ensemble: P(Y = A | |Y| = k) = det(L_A) / e_k(λ_1..λ_N), with e_k the k-th elementary
// symmetric polynomial of L's eigenvalues. The kernel is the Gaussian/RBF similarity on
// Euclidean distance, L_ij = exp(−‖x_i − x_j‖² / (2σ²)) (positive definite for distinct points;
// the raw distance matrix is not PSD and cannot be an L-ensemble).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "common/core/random.h"

namespace gtos::opt {

// points: (N x d), one point per row. sigma > 0.
Eigen::MatrixXd RbfKernel(const Eigen::MatrixXd& points, double sigma);
// Median of the N(N−1)/2 pairwise Euclidean distances (the median heuristic for σ); 0 for N < 2.
double MedianPairwiseDistance(const Eigen::MatrixXd& points);

// e[n][l] = e_l(λ_1..λ_n) for n ∈ [0, N], l ∈ [0, k] by e_l^n = e_l^{n−1} + λ_n e_{l−1}^{n−1}.
// Returns an ((N+1) x (k+1)) table.
Eigen::MatrixXd ElementarySymmetricPolynomials(const Eigen::VectorXd& lambda, int k);

class KDpp {
 public:
  // l: (N x N) symmetric PSD. Decomposes it once (O(N³)). Throws gtos::Error when k < 1 or k
  // exceeds the kernel's numerical rank (eigenvalues > max λ · N · ε).
  KDpp(const Eigen::MatrixXd& l, int k);

  int size() const { return static_cast<int>(values_.size()); }
  int k() const { return k_; }
  const Eigen::VectorXd& eigenvalues() const { return values_; }  // ascending, L's scale
  // e_k(λ) of L's eigenvalues.
  double NormalizerEk() const;

  // One exact sample: k distinct indices, ascending. O(N k²) after the decomposition; the
  // only allocations are the sample's (N x k) basis and the result.
  std::vector<int> Sample(Rng* rng) const;

  // Exact inclusion probabilities P(i ∈ Y), (N), summing to k:
  // Σ_n v_n(i)² λ_n e_{k−1}(λ without n) / e_k(λ).
  Eigen::VectorXd Marginals() const;

 private:
  Eigen::VectorXd values_;   // eigenvalues, as L's
  Eigen::VectorXd scaled_;   // eigenvalues / their mean (e_l ratios are scale-free)
  double scale_ = 1.0;
  Eigen::MatrixXd vectors_;  // (N x N) orthonormal
  Eigen::MatrixXd esp_;      // of scaled_, ((N+1) x (k+1))
  int k_ = 0;
};

struct DppSubsetOptions {
  int k = 20;            // points per subset (N = 20 in the paper)
  int count = 2;         // disjoint subsets (P_DPP1, P_DPP2)
  // Further disjoint subsets after the `count` of size k, of these sizes (the head-to-head
  // experiment's P_DPP3, P_DPP4): the first `count` subsets do not depend on them.
  std::vector<int> extra_sizes;
  double sigma = 0.0;    // RBF bandwidth in the points' units; 0 → median pairwise distance
  void Validate() const;  // throws gtos::Error naming the field
  std::vector<int> Sizes() const;  // count times k, then extra_sizes
};

// Disjoint k-DPP subsets of the rows of points (N x d), of the sizes options.Sizes(): subset s
// is an exact k-DPP sample on the points not taken by subsets 0..s−1, with one σ for all (median
// heuristic over all the points unless given). Each subset's indices (into points) ascend.
// Throws gtos::Error when the sizes add up to more than N or a subset's kernel has rank below its
// size (e.g. many identical points).
std::vector<std::vector<int>> DisjointKDppSubsets(const Eigen::MatrixXd& points,
                                                  const DppSubsetOptions& options, Rng* rng);

}  // namespace gtos::opt
