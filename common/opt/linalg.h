// Small dense linear-algebra helpers shared by the optimizers. linalg.cc is the only translation
// unit that instantiates Eigen's dynamic SelfAdjointEigenSolver (slow to compile).
#pragma once

#include <Eigen/Core>

namespace gtos::opt {

// Eigendecomposition of a symmetric matrix a (n x n; only the lower triangle is read):
// a = vectors * diag(values) * vectorsᵀ, values ascending (n), vectors orthonormal (n x n).
// Deterministic for a given build and host.
void SymmetricEigen(const Eigen::MatrixXd& a, Eigen::VectorXd* values, Eigen::MatrixXd* vectors);

}  // namespace gtos::opt
