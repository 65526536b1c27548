// Sparse convex QP solver, factored by SuiteSparse:
//
//   minimize ½ xᵀ P x + qᵀ x   subject to   l <= A x <= u      (P symmetric PSD, l_i may be -inf,
//                                                              u_i +inf, l_i = u_i an equality)
//
// Default: a primal-dual interior-point method (Mehrotra predictor-corrector) on the
// Ruiz-equilibrated problem. Each iteration factors the quasi-definite KKT matrix
// [[P + A_Iᵀ D A_I + δI, A_Eᵀ], [A_E, -δI]] (equality rows A_E, inequality rows A_I with the
// barrier weights D) once with SuiteSparse LDL in an AMD ordering, and solves it twice with
// iterative refinement against the unregularised matrix. It converges in 15-40 iterations to
// KKT residuals ~1e-10, independently of the conditioning that slows first-order methods.
//
// Fallback (and kAdmm): OSQP's ADMM (Stellato et al., Math. Prog. Comp. 12, 2020) written from
// the published algorithm. Each ADMM step solves the SPD reduced system
// (P + σI + Aᵀ diag(ρ) A) x̃ = rhs, factored once per ρ by CHOLMOD (AMD ordering), on the
// equilibrated problem; ρ is per row (×1e3 on equalities) and adapted to balance the residuals.
// After ADMM, "polishing" guesses the active set from the duals and solves the
// equality-constrained KKT system (δ-regularised Schur form, again CHOLMOD, with iterative
// refinement), a primal-dual active-set iteration that can cycle on large problems (it did on
// the 1100-point Monza QPs, which is why the interior point is the default). Primal and dual
// infeasibility are detected with OSQP's certificates: when the interior point does not
// converge, ADMM runs and says why.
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

enum class QpMethod { kInteriorPoint, kAdmm };

struct SparseQpSettings {
  // kInteriorPoint: a primal-dual interior-point method (Mehrotra predictor-corrector) whose
  // quasi-definite KKT systems are factored by SuiteSparse LDL with an AMD ordering; when it does
  // not converge (an infeasible or unbounded problem), ADMM runs and certifies why.
  // kAdmm: OSQP's ADMM with CHOLMOD and active-set polishing only.
  QpMethod method = QpMethod::kInteriorPoint;
  int ipm_max_iter = 80;
  double ipm_eps = 1e-10;             // on the equilibrated problem: residuals and mean s·z
  double ipm_regularization = 1e-9;   // static δ of the KKT matrix (removed by refinement)
  int ipm_refine = 3;                 // iterative-refinement steps per solve
  // ADMM:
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
  QpMethod method = QpMethod::kInteriorPoint;  // the method that produced this result
  Eigen::VectorXd x, y, z;  // primal, dual (y > 0: upper bound active, y < 0: lower), z = A x
  int iterations = 0;              // of the method that produced the result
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
