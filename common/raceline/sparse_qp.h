// Sparse convex QP solver: OSQP's ADMM (Stellato et al., Math. Prog. Comp. 12, 2020) written
// from the published algorithm, with its linear systems factored by SuiteSparse CHOLMOD.
//
//   minimize ½ xᵀ P x + qᵀ x   subject to   l <= A x <= u      (P symmetric PSD, l_i may be -inf,
//                                                              u_i +inf, l_i = u_i an equality)
//
// Each ADMM step solves the SPD reduced system (P + σI + Aᵀ diag(ρ) A) x̃ = rhs, factored once per
// ρ by CHOLMOD (AMD ordering), on the Ruiz-equilibrated problem. ρ is per row (×1e3 on equalities) and adapted to balance the
// residuals. After ADMM, "polishing" guesses the active set from the duals and solves the
// equality-constrained KKT system (δ-regularised Schur form, again CHOLMOD, with iterative
// refinement against the exact KKT system), which gives solutions to ~1e-10 rather than ADMM's
// ~1e-4. Primal and dual infeasibility are detected with OSQP's certificates.
#pragma once

#include <Eigen/SparseCore>
#include <string>

namespace gtos {

struct SparseQp {
  Eigen::SparseMatrix<double> P;  // n x n, full symmetric storage (both triangles)
  Eigen::VectorXd q;              // n
  Eigen::SparseMatrix<double> A;  // m x n
  Eigen::VectorXd l, u;           // m; use ±infinity for one-sided rows
};

struct SparseQpSettings {
  double rho = 0.1;
  double sigma = 1e-6;
  double alpha = 1.6;         // over-relaxation
  int max_iter = 20000;
  double eps_abs = 1e-6;
  double eps_rel = 1e-6;
  double eps_pinf = 1e-6;     // infeasibility certificate tolerances
  double eps_dinf = 1e-6;
  int check_every = 25;
  bool adaptive_rho = true;
  int scaling_iterations = 10;  // Ruiz equilibration passes (0: none)
  bool polish = true;
  double polish_delta = 1e-7;
  int polish_refine = 12;
  int polish_rounds = 12;      // active-set corrections
};

enum class QpStatus { kSolved, kSolvedInaccurate, kPrimalInfeasible, kDualInfeasible, kMaxIter };
const char* QpStatusName(QpStatus s);

struct SparseQpResult {
  QpStatus status = QpStatus::kMaxIter;
  Eigen::VectorXd x, y, z;  // primal, dual (y > 0: upper bound active, y < 0: lower), z = A x
  int iterations = 0;
  int factorizations = 0;
  bool polished = false;
  int polish_rounds = 0;
  double objective = 0.0;
  // KKT residuals at the returned point (infinity norms):
  double primal_residual = 0.0;   // distance of A x to [l, u]
  double dual_residual = 0.0;     // |P x + q + Aᵀ y|
  double complementarity = 0.0;   // max over rows of |y_i| * distance of (A x)_i to its active bound
  double dual_sign_violation = 0.0;  // y_i > 0 where u_i is inf, y_i < 0 where l_i is -inf
  std::string message;            // for infeasibility: the certificate's rows
  int certificate_row = -1;       // primal infeasibility: the row with the largest |δy|
};

// Solves the QP. Throws gtos::Error when the data are inconsistent (sizes, a row with l > u or
// NaN bounds: write contradictions as separate one-sided rows, which the solver certifies as
// kPrimalInfeasible).
SparseQpResult SolveSparseQp(const SparseQp& qp, const SparseQpSettings& settings = {});

// KKT residuals of (x, y) for the QP (fills the residual fields of *r).
void QpKktResiduals(const SparseQp& qp, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                    SparseQpResult* r);

}  // namespace gtos
