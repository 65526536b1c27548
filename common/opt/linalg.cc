#include "common/opt/linalg.h"

#include <Eigen/Eigenvalues>

#include "common/core/error.h"

namespace gtos::opt {

void SymmetricEigen(const Eigen::MatrixXd& a, Eigen::VectorXd* values, Eigen::MatrixXd* vectors) {
  GTOS_CHECK(a.rows() == a.cols(), "SymmetricEigen needs a square matrix");
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(a, Eigen::ComputeEigenvectors);
  GTOS_CHECK(solver.info() == Eigen::Success, "SelfAdjointEigenSolver did not converge");
  *values = solver.eigenvalues();
  *vectors = solver.eigenvectors();
}

}  // namespace gtos::opt
