// Small dense linear-algebra helpers shared by the optimizers. linalg.cc is the only translation
// unit that instantiates Eigen's dynamic SelfAdjointEigenSolver (slow to compile).
#pragma once

#include <algorithm>
#include <limits>

#include <Eigen/Core>

namespace gtos::opt {

// Largest / smallest coefficient of a vector expression (v.size() > 0). Plain loops: g++ 12
// reports false -Wmaybe-uninitialized warnings inside Eigen's AVX-512 maxCoeff/minCoeff.
template <class V>
double MaxOf(const V& v) {
  double m = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < v.size(); ++i) m = std::max(m, static_cast<double>(v(i)));
  return m;
}
template <class V>
double MinOf(const V& v) {
  double m = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < v.size(); ++i) m = std::min(m, static_cast<double>(v(i)));
  return m;
}

// Eigendecomposition of a symmetric matrix a (n x n; only the lower triangle is read):
// a = vectors * diag(values) * vectorsᵀ, values ascending (n), vectors orthonormal (n x n).
// Deterministic for a given build and host.
void SymmetricEigen(const Eigen::MatrixXd& a, Eigen::VectorXd* values, Eigen::MatrixXd* vectors);

}  // namespace gtos::opt
