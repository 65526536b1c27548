// The sparse ADMM/CHOLMOD QP solver against independent dense solves (brute-force active sets
// with Eigen's dense LU), its KKT residuals, and its infeasibility certificates.
// GCC 12 with -march=native (AVX-512) reports -Wmaybe-uninitialized inside Eigen's dense
// kernels (a false positive in the intrinsics headers); silenced for this file only.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <vector>

#include "common/raceline/sparse_qp.h"

namespace gtos {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Dense oracle: enumerate every assignment of rows to {inactive, at lower, at upper}, solve the
// equality-constrained KKT system densely, keep the one that is primal feasible with duals of
// the right signs (for a strictly convex QP that KKT point is the unique optimum).
Eigen::VectorXd DenseBruteForce(const Eigen::MatrixXd& P, const Eigen::VectorXd& q,
                                const Eigen::MatrixXd& A, const Eigen::VectorXd& l,
                                const Eigen::VectorXd& u, int* found) {
  const int n = static_cast<int>(P.rows()), m = static_cast<int>(A.rows());
  int combos = 1;
  for (int i = 0; i < m; ++i) combos *= 3;
  *found = 0;
  Eigen::VectorXd best;
  for (int c = 0; c < combos; ++c) {
    std::vector<int> state(m);
    int v = c;
    bool skip = false;
    for (int i = 0; i < m; ++i) {
      state[i] = v % 3;
      v /= 3;
      if (state[i] == 1 && !std::isfinite(l[i])) skip = true;
      if (state[i] == 2 && !std::isfinite(u[i])) skip = true;
    }
    if (skip) continue;
    std::vector<int> act;
    for (int i = 0; i < m; ++i) if (state[i] != 0) act.push_back(i);
    const int na = static_cast<int>(act.size());
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + na, n + na);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + na);
    K.topLeftCorner(n, n) = P;
    rhs.head(n) = -q;
    for (int k = 0; k < na; ++k) {
      K.block(n + k, 0, 1, n) = A.row(act[k]);
      K.block(0, n + k, n, 1) = A.row(act[k]).transpose();
      rhs[n + k] = state[act[k]] == 1 ? l[act[k]] : u[act[k]];
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
    if (lu.rank() < n + na) continue;
    const Eigen::VectorXd sol = lu.solve(rhs);
    const Eigen::VectorXd x = sol.head(n);
    const Eigen::VectorXd ax = A * x;
    bool ok = true;
    for (int i = 0; i < m && ok; ++i) ok = ax[i] >= l[i] - 1e-9 && ax[i] <= u[i] + 1e-9;
    for (int k = 0; k < na && ok; ++k) {
      const double y = sol[n + k];
      ok = state[act[k]] == 1 ? y <= 1e-9 : y >= -1e-9;
    }
    if (ok) {
      ++*found;
      best = x;
    }
  }
  return best;
}

SparseQp ToSparse(const Eigen::MatrixXd& P, const Eigen::VectorXd& q, const Eigen::MatrixXd& A,
                  const Eigen::VectorXd& l, const Eigen::VectorXd& u) {
  SparseQp qp;
  qp.P = P.sparseView();
  qp.q = q;
  qp.A = A.sparseView();
  qp.l = l;
  qp.u = u;
  return qp;
}

TEST(SparseQpTest, MatchesDenseBruteForceWithKktResidualsBelow1e6) {
  // A fixed, well-conditioned strictly convex QP with a mix of bound types, some active.
  const int n = 5, m = 7;
  Eigen::MatrixXd B(n, n);
  B << 2, 0.3, -0.1, 0.0, 0.5,
       0.1, 1.5, 0.2, -0.4, 0.0,
       0.0, -0.2, 1.8, 0.3, 0.1,
       0.4, 0.0, 0.1, 1.2, -0.3,
       -0.2, 0.1, 0.0, 0.2, 1.1;
  const Eigen::MatrixXd P = B.transpose() * B;
  Eigen::VectorXd q(n);
  q << -3, 2, -1, 4, -2;
  Eigen::MatrixXd A(m, n);
  A << 1, 0, 0, 0, 0,
       0, 1, 0, 0, 0,
       0, 0, 1, 1, 0,
       1, -1, 0, 0, 1,
       0, 0, 0, 1, 0,
       1, 1, 1, 1, 1,
       0, 0, 2, 0, -1;
  Eigen::VectorXd l(m), u(m);
  l << -0.5, -kInf, -1, 0.2, -2, -kInf, 1.0;
  u << 0.5, 0.3, 1, kInf, 2, 1.5, 1.0;  // last row an equality
  int found = 0;
  const Eigen::VectorXd x_dense = DenseBruteForce(P, q, A, l, u, &found);
  ASSERT_EQ(found, 1);
  const SparseQp qp = ToSparse(P, q, A, l, u);
  // Both methods: the interior point (default) and ADMM with active-set polishing.
  for (QpMethod method : {QpMethod::kInteriorPoint, QpMethod::kAdmm}) {
    SparseQpSettings s;
    s.method = method;
    const SparseQpResult r = SolveSparseQp(qp, s);
    ASSERT_EQ(r.status, QpStatus::kSolved) << r.message;
    EXPECT_EQ(r.method, method);
    if (method == QpMethod::kAdmm) {
      EXPECT_TRUE(r.polished);
    }
    EXPECT_LT((r.x - x_dense).lpNorm<Eigen::Infinity>(), 1e-6);
    EXPECT_LT(r.primal_residual, 1e-6);
    EXPECT_LT(r.dual_residual, 1e-6);
    EXPECT_LT(r.complementarity, 1e-6);
    EXPECT_LT(r.dual_sign_violation, 1e-6);
  }
  // At least one inequality is active at the oracle (so the test exercises the active set).
  const Eigen::VectorXd ax = A * x_dense;
  int active = 0;
  for (int i = 0; i < m - 1; ++i) active += (std::fabs(ax[i] - l[i]) < 1e-9 || std::fabs(ax[i] - u[i]) < 1e-9);
  EXPECT_GE(active, 1);
}

TEST(SparseQpTest, UnconstrainedOptimumIsTheNewtonPoint) {
  // min ½ xᵀPx + qᵀx with loose bounds: x* = -P⁻¹q.
  Eigen::MatrixXd P(3, 3);
  P << 4, 1, 0, 1, 3, 0.5, 0, 0.5, 2;
  Eigen::VectorXd q(3);
  q << 1, -2, 0.5;
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(3, 3);
  Eigen::VectorXd l = Eigen::VectorXd::Constant(3, -100), u = Eigen::VectorXd::Constant(3, 100);
  const Eigen::VectorXd x = -P.ldlt().solve(q);
  for (QpMethod method : {QpMethod::kInteriorPoint, QpMethod::kAdmm}) {
    SparseQpSettings s;
    s.method = method;
    const SparseQpResult r = SolveSparseQp(ToSparse(P, q, A, l, u), s);
    ASSERT_EQ(r.status, QpStatus::kSolved);
    EXPECT_LT((r.x - x).lpNorm<Eigen::Infinity>(), 1e-8);
  }
}

TEST(SparseQpTest, ContradictoryRowsAreCertifiedPrimalInfeasible) {
  // x >= 1 and x <= 0 as two rows.
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(1, 1);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(1);
  Eigen::MatrixXd A(2, 1);
  A << 1, 1;
  Eigen::VectorXd l(2), u(2);
  l << 1, -kInf;
  u << kInf, 0;
  // The interior point does not converge; ADMM then certifies the infeasibility.
  const SparseQpResult r = SolveSparseQp(ToSparse(P, q, A, l, u));
  EXPECT_EQ(r.status, QpStatus::kPrimalInfeasible);
  EXPECT_EQ(r.method, QpMethod::kAdmm);
  EXPECT_NE(r.message.find("infeasible"), std::string::npos);
}

TEST(SparseQpTest, UnboundedObjectiveIsCertifiedDualInfeasible) {
  // min -x subject to x >= 0 (no upper bound).
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(1, 1);
  Eigen::VectorXd q = Eigen::VectorXd::Constant(1, -1.0);
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(1, 1);
  Eigen::VectorXd l = Eigen::VectorXd::Zero(1), u = Eigen::VectorXd::Constant(1, kInf);
  const SparseQpResult r = SolveSparseQp(ToSparse(P, q, A, l, u));
  EXPECT_EQ(r.status, QpStatus::kDualInfeasible);
}

}  // namespace
}  // namespace gtos
