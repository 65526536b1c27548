#include "common/opt/dpp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "common/core/error.h"
#include "common/opt/linalg.h"

namespace gtos::opt {

Eigen::MatrixXd RbfKernel(const Eigen::MatrixXd& points, double sigma) {
  if (!(sigma > 0.0) || !std::isfinite(sigma))
    throw Error("dpp kernel sigma = " + std::to_string(sigma) + ": must be finite and > 0");
  const Eigen::Index n = points.rows();
  Eigen::MatrixXd l(n, n);
  const double inv = 1.0 / (2.0 * sigma * sigma);
  for (Eigen::Index j = 0; j < n; ++j) {
    l(j, j) = 1.0;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      const double v = std::exp(-(points.row(i) - points.row(j)).squaredNorm() * inv);
      l(i, j) = v;
      l(j, i) = v;
    }
  }
  return l;
}

double MedianPairwiseDistance(const Eigen::MatrixXd& points) {
  const Eigen::Index n = points.rows();
  if (n < 2) return 0.0;
  std::vector<double> d;
  d.reserve(static_cast<std::size_t>(n * (n - 1) / 2));
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j) d.push_back((points.row(i) - points.row(j)).norm());
  const std::size_t m = d.size() / 2;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(m), d.end());
  if (d.size() % 2 == 1) return d[m];
  const double hi = d[m];
  const double lo = *std::max_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(m));
  return 0.5 * (lo + hi);
}

Eigen::MatrixXd ElementarySymmetricPolynomials(const Eigen::VectorXd& lambda, int k) {
  GTOS_CHECK(k >= 0, "k must be >= 0");
  const Eigen::Index n = lambda.size();
  Eigen::MatrixXd e = Eigen::MatrixXd::Zero(n + 1, k + 1);
  for (Eigen::Index r = 0; r <= n; ++r) e(r, 0) = 1.0;
  for (Eigen::Index r = 1; r <= n; ++r)
    for (int l = 1; l <= k; ++l) e(r, l) = e(r - 1, l) + lambda[r - 1] * e(r - 1, l - 1);
  return e;
}

KDpp::KDpp(const Eigen::MatrixXd& l, int k) : k_(k) {
  if (l.rows() != l.cols() || l.rows() == 0)
    throw Error("dpp: the kernel must be a non-empty square matrix");
  const auto n = static_cast<int>(l.rows());
  if (k < 1 || k > n)
    throw Error("dpp: k = " + std::to_string(k) + " must be in [1, " + std::to_string(n) +
                "] (the number of points)");
  SymmetricEigen(l, &values_, &vectors_);
  const double top = MaxOf(values_);
  const double tol = top * n * std::numeric_limits<double>::epsilon();
  int rank = 0;
  for (Eigen::Index i = 0; i < values_.size(); ++i) {
    if (values_[i] > tol) {
      ++rank;
    } else {
      values_[i] = 0.0;  // numerically zero (or a rounding negative): never selected
    }
  }
  if (k > rank)
    throw Error("dpp: k = " + std::to_string(k) + " exceeds the numerical rank " +
                std::to_string(rank) + " of the kernel on " + std::to_string(n) +
                " points; lower k, remove duplicate points or narrow the kernel sigma");
  scale_ = values_.mean();
  scaled_ = values_ / scale_;
  esp_ = ElementarySymmetricPolynomials(scaled_, k);
}

double KDpp::NormalizerEk() const { return esp_(size(), k_) * std::pow(scale_, k_); }

std::vector<int> KDpp::Sample(Rng* rng) const {
  const int n = size();
  // Phase 1 (Alg. 8): choose k eigenvectors, n = N down to 1.
  std::vector<int> chosen;
  chosen.reserve(static_cast<std::size_t>(k_));
  int l = k_;
  for (int r = n; r >= 1 && l > 0; --r) {
    const double num = scaled_[r - 1] * esp_(r - 1, l - 1);
    const double den = esp_(r, l);
    const double p = den > 0.0 ? num / den : 0.0;
    if (rng->Uniform() < p) {
      chosen.push_back(r - 1);
      --l;
    }
  }
  GTOS_CHECK(l == 0, "k-DPP phase 1 must choose k eigenvectors");

  // Phase 2 (Alg. 1): sample from the projection DPP on span{v_j : j ∈ chosen}.
  Eigen::MatrixXd v(n, k_);
  for (int c = 0; c < k_; ++c) v.col(c) = vectors_.col(chosen[static_cast<std::size_t>(c)]);
  Eigen::VectorXd weights(n), vj(n);
  std::vector<int> items;
  items.reserve(static_cast<std::size_t>(k_));
  for (int cols = k_; cols > 0; --cols) {
    // P(i) ∝ Σ_c V_ic² (squared row norms; they sum to the number of columns).
    weights = v.leftCols(cols).rowwise().squaredNorm();
    const double total = weights.sum();
    double u = rng->Uniform() * total;
    int item = -1;
    for (int i = 0; i < n; ++i) {
      if (weights[i] <= 0.0) continue;
      item = i;
      if (u < weights[i]) break;
      u -= weights[i];
    }
    GTOS_CHECK(item >= 0, "projection DPP with an empty basis");
    GTOS_CHECK(std::find(items.begin(), items.end(), item) == items.end(), "item drawn twice");
    items.push_back(item);
    if (cols == 1) break;
    // Restrict the basis to vectors orthogonal to e_item: eliminate with the column of largest
    // |V_item,c|, drop it, re-orthonormalize (modified Gram–Schmidt).
    int j = 0;
    for (int c = 1; c < cols; ++c)
      if (std::abs(v(item, c)) > std::abs(v(item, j))) j = c;
    vj = v.col(j);
    const double pivot = vj[item];
    for (int c = 0; c < cols; ++c)
      if (c != j) v.col(c) -= vj * (v(item, c) / pivot);
    v.col(j) = v.col(cols - 1);
    v.row(item).setZero();
    for (int c = 0; c < cols - 1; ++c) {
      for (int q = 0; q < c; ++q) v.col(c) -= v.col(q).dot(v.col(c)) * v.col(q);
      const double norm = v.col(c).norm();
      GTOS_CHECK(norm > 0.0, "projection DPP basis lost rank");
      v.col(c) /= norm;
    }
  }
  std::sort(items.begin(), items.end());
  return items;
}

Eigen::VectorXd KDpp::Marginals() const {
  const int n = size();
  Eigen::VectorXd w(n);  // w_r = λ_r e_{k−1}(λ without r) / e_k(λ)
  Eigen::VectorXd others(n - 1);
  for (int r = 0; r < n; ++r) {
    for (int i = 0, o = 0; i < n; ++i)
      if (i != r) others[o++] = scaled_[i];
    const double e_km1 = ElementarySymmetricPolynomials(others, k_ - 1)(n - 1, k_ - 1);
    w[r] = scaled_[r] * e_km1 / esp_(n, k_);
  }
  return vectors_.cwiseAbs2() * w;
}

void DppSubsetOptions::Validate() const {
  if (k < 1) throw Error("dpp.k = " + std::to_string(k) + ": must be >= 1");
  if (count < 1) throw Error("dpp.count = " + std::to_string(count) + ": must be >= 1");
  if (!(sigma >= 0.0) || !std::isfinite(sigma))
    throw Error("dpp.sigma = " + std::to_string(sigma) + ": must be >= 0 (0 = median heuristic)");
  for (int e : extra_sizes) {
    if (e < 1) throw Error("dpp.extra_sizes: a subset size " + std::to_string(e) + " must be >= 1");
  }
}

std::vector<int> DppSubsetOptions::Sizes() const {
  std::vector<int> out(static_cast<std::size_t>(count), k);
  out.insert(out.end(), extra_sizes.begin(), extra_sizes.end());
  return out;
}

std::vector<std::vector<int>> DisjointKDppSubsets(const Eigen::MatrixXd& points,
                                                  const DppSubsetOptions& options, Rng* rng) {
  options.Validate();
  const auto n = static_cast<int>(points.rows());
  const std::vector<int> sizes = options.Sizes();
  long long need = 0;
  std::string list;
  for (int k : sizes) {
    need += k;
    list += (list.empty() ? "" : " + ") + std::to_string(k);
  }
  if (need > n)
    throw Error("dpp: " + std::to_string(sizes.size()) + " disjoint subsets of " + list + " = " + std::to_string(need) +
                " points but the set has " + std::to_string(n) +
                "; lower the subset sizes or enlarge the near-optimal set (d_near)");
  double sigma = options.sigma;
  if (sigma == 0.0) sigma = MedianPairwiseDistance(points);
  if (!(sigma > 0.0))
    throw Error("dpp: all points coincide (median distance 0); give dpp.sigma > 0 or more distinct points");
  std::vector<int> remaining(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) remaining[static_cast<std::size_t>(i)] = i;
  std::vector<std::vector<int>> subsets;
  for (const int k : sizes) {
    Eigen::MatrixXd sub(static_cast<Eigen::Index>(remaining.size()), points.cols());
    for (std::size_t r = 0; r < remaining.size(); ++r)
      sub.row(static_cast<Eigen::Index>(r)) = points.row(remaining[r]);
    const KDpp dpp(RbfKernel(sub, sigma), k);
    std::vector<int> picked = dpp.Sample(rng);
    std::vector<int> subset;
    for (int p : picked) subset.push_back(remaining[static_cast<std::size_t>(p)]);
    std::vector<int> rest;
    for (std::size_t r = 0, q = 0; r < remaining.size(); ++r) {
      if (q < picked.size() && picked[q] == static_cast<int>(r)) {
        ++q;
      } else {
        rest.push_back(remaining[r]);
      }
    }
    remaining = std::move(rest);
    subsets.push_back(std::move(subset));
  }
  return subsets;
}

}  // namespace gtos::opt
