// The Eigen/CHOLMOD templates of the race-line code live in this one file (compile time).
// GCC 12 with -march=native (AVX-512) reports -Wmaybe-uninitialized inside Eigen's vectorised
// reductions (a known false positive in the intrinsics headers); silenced for this file only.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "common/raceline/sparse_qp.h"

#include <Eigen/CholmodSupport>
#include <amd.h>
extern "C" {
#include <ldl.h>  // SuiteSparse LDL has no C++ guard of its own
}
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/core/error.h"

namespace gtos {
namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Vec = Eigen::VectorXd;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Loops rather than Eigen reductions: Eigen's vectorised max-reductions trip GCC 12's
// -Wmaybe-uninitialized inside the AVX-512 intrinsics (a false positive).
double InfNorm(const Vec& v) {
  double m = 0.0;
  for (Eigen::Index i = 0; i < v.size(); ++i) m = std::max(m, std::fabs(v[i]));
  return m;
}

Vec Project(const Vec& v, const Vec& l, const Vec& u) {
  Vec out(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) out[i] = std::min(std::max(v[i], l[i]), u[i]);
  return out;
}

// A CHOLMOD LLᵀ factorisation (simplicial, AMD ordering) of an SPD matrix whose pattern is fixed.
class CholmodFactor {
 public:
  void Factor(const SpMat& k) {
    if (!analyzed_) {
      solver_.analyzePattern(k);
      analyzed_ = true;
    }
    solver_.factorize(k);
    if (solver_.info() != Eigen::Success) {
      throw Error("sparse QP: CHOLMOD could not factor the reduced KKT matrix (not positive "
                  "definite: check that P is PSD and the data are finite)");
    }
  }
  Vec Solve(const Vec& b) const { return solver_.solve(b); }

 private:
  Eigen::CholmodSimplicialLLT<SpMat, Eigen::Lower> solver_;
  bool analyzed_ = false;
};

SpMat Identity(Eigen::Index n, double v) {
  SpMat I(n, n);
  I.setIdentity();
  return I * v;
}

void Validate(const SparseQp& qp) {
  const Eigen::Index n = qp.P.rows(), m = qp.A.rows();
  if (qp.P.cols() != n || qp.q.size() != n || qp.A.cols() != n || qp.l.size() != m ||
      qp.u.size() != m) {
    throw Error("sparse QP: inconsistent sizes of P, q, A, l, u");
  }
  for (Eigen::Index i = 0; i < m; ++i) {
    if (std::isnan(qp.l[i]) || std::isnan(qp.u[i]) || qp.l[i] > qp.u[i] || qp.l[i] == kInf ||
        qp.u[i] == -kInf) {
      throw Error("sparse QP: row " + std::to_string(i) + " has bounds l > u or NaN; state a "
                  "contradiction as two one-sided rows so that the solver can certify it");
    }
  }
  if (!qp.q.allFinite()) throw Error("sparse QP: q has non-finite entries");
}

}  // namespace

const char* QpStatusName(QpStatus s) {
  switch (s) {
    case QpStatus::kSolved: return "solved";
    case QpStatus::kSolvedInaccurate: return "solved_inaccurate";
    case QpStatus::kPrimalInfeasible: return "primal_infeasible";
    case QpStatus::kDualInfeasible: return "dual_infeasible";
    case QpStatus::kMaxIter: return "max_iterations";
  }
  return "?";
}

void QpKktResiduals(const SparseQp& qp, const Vec& x, const Vec& y, SparseQpResult* r) {
  const Vec ax = qp.A * x;
  const Vec px = qp.P * x;
  r->primal_residual = InfNorm(ax - Project(ax, qp.l, qp.u));
  r->dual_residual = InfNorm(px + qp.q + qp.A.transpose() * y);
  double comp = 0.0, sign = 0.0;
  for (Eigen::Index i = 0; i < ax.size(); ++i) {
    if (y[i] > 0.0) {
      comp = std::max(comp, y[i] * (std::isfinite(qp.u[i]) ? std::fabs(qp.u[i] - ax[i]) : 1.0));
      if (!std::isfinite(qp.u[i])) sign = std::max(sign, y[i]);
    } else if (y[i] < 0.0) {
      comp = std::max(comp, -y[i] * (std::isfinite(qp.l[i]) ? std::fabs(ax[i] - qp.l[i]) : 1.0));
      if (!std::isfinite(qp.l[i])) sign = std::max(sign, -y[i]);
    }
  }
  r->complementarity = comp;
  r->dual_sign_violation = sign;
  r->objective = 0.5 * x.dot(px) + qp.q.dot(x);
}

namespace {

// Polishing: the equality-constrained QP on the guessed active set, solved through the
// δ-regularised KKT system [[P + δI, Aₐᵀ], [Aₐ, -δI]] in its Schur (SPD) form
// (P + δI + AₐᵀAₐ/δ), with iterative refinement against the unregularised system. When the
// guess is wrong (an inactive row violated, or an active row's dual of the wrong sign), the
// active set is corrected and the solve repeated (a primal-dual active-set iteration).
bool Polish(const SparseQp& qp, const SparseQpSettings& s, const Vec& z, const Vec& y,
            SparseQpResult* out) {
  const Eigen::Index n = qp.P.rows(), m = qp.A.rows();
  // state: 0 inactive, 1 at lower, 2 at upper.
  std::vector<int> state(m, 0);
  for (Eigen::Index i = 0; i < m; ++i) {
    const bool eq = qp.l[i] == qp.u[i];
    const bool lower = std::isfinite(qp.l[i]) && (eq || z[i] - qp.l[i] < -y[i]);
    const bool upper = std::isfinite(qp.u[i]) && !lower && (qp.u[i] - z[i] < y[i]);
    state[i] = lower ? 1 : (upper ? 2 : 0);
  }
  const Eigen::SparseMatrix<double, Eigen::RowMajor> ar = qp.A;
  // Duals within tol of zero are weakly active: keep them (their sign is regularisation noise).
  const double d = s.polish_delta, tol = 1e-7;
  std::vector<int> rows;
  std::vector<double> b;
  std::vector<Eigen::Triplet<double>> trip;
  for (int round = 0; round < s.polish_rounds; ++round) {
    rows.clear();
    b.clear();
    trip.clear();
    for (Eigen::Index i = 0; i < m; ++i) {
      if (state[i] == 0) continue;
      const int k = static_cast<int>(rows.size());
      rows.push_back(static_cast<int>(i));
      b.push_back(state[i] == 1 ? qp.l[i] : qp.u[i]);
      for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(ar, i); it; ++it) {
        trip.emplace_back(k, static_cast<int>(it.col()), it.value());
      }
    }
    const Eigen::Index na = static_cast<Eigen::Index>(rows.size());
    SpMat aa(na, n);
    aa.setFromTriplets(trip.begin(), trip.end());
    const Vec bb = Eigen::Map<const Vec>(b.data(), na);
    const SpMat k = SpMat(qp.P + Identity(n, d) + SpMat(aa.transpose() * aa) / d);
    CholmodFactor f;
    f.Factor(k);
    ++out->factorizations;
    Vec x = Vec::Zero(n), ya = Vec::Zero(na);
    for (int it = 0; it <= s.polish_refine; ++it) {
      const Vec r1 = -qp.q - qp.P * x - aa.transpose() * ya;
      const Vec r2 = bb - aa * x;
      if (std::max(InfNorm(r1), InfNorm(r2)) < 1e-14) break;
      const Vec dx = f.Solve(r1 + aa.transpose() * r2 / d);
      const Vec dy = (aa * dx - r2) / d;
      x += dx;
      ya += dy;
    }
    // Correct the active set: drop rows whose dual has the wrong sign, add violated rows.
    const Vec ax = qp.A * x;
    bool changed = false;
    for (Eigen::Index k2 = 0; k2 < na; ++k2) {
      const int i = rows[k2];
      if (qp.l[i] == qp.u[i]) continue;
      if ((state[i] == 1 && ya[k2] > tol) || (state[i] == 2 && ya[k2] < -tol)) {
        state[i] = 0;
        changed = true;
      }
    }
    for (Eigen::Index i = 0; i < m; ++i) {
      if (state[i] != 0) continue;
      if (ax[i] < qp.l[i] - tol) { state[i] = 1; changed = true; }
      else if (ax[i] > qp.u[i] + tol) { state[i] = 2; changed = true; }
    }
    if (changed) continue;
    Vec yf = Vec::Zero(m);
    for (Eigen::Index k2 = 0; k2 < na; ++k2) yf[rows[k2]] = ya[k2];
    SparseQpResult trial;
    QpKktResiduals(qp, x, yf, &trial);
    if (trial.primal_residual > 1e-7 || trial.dual_residual > 1e-7) return false;
    out->x = x;
    out->y = yf;
    out->z = ax;
    out->primal_residual = trial.primal_residual;
    out->dual_residual = trial.dual_residual;
    out->complementarity = trial.complementarity;
    out->dual_sign_violation = trial.dual_sign_violation;
    out->objective = trial.objective;
    out->polished = true;
    out->polish_rounds = round + 1;
    return true;
  }
  return false;
}

}  // namespace

namespace {

// Ruiz equilibration of the KKT matrix [[P, Aᵀ], [A, 0]] (OSQP §5.1): P̄ = c D P D, q̄ = c D q,
// Ā = E A D, l̄ = E l, ū = E u, then a cost scaling c.
SparseQp Equilibrate(const SparseQp& q, int iters, Vec* dv, Vec* ev, double* cost) {
  const Eigen::Index n = q.P.rows(), m = q.A.rows();
  SparseQp s = q;
  *dv = Vec::Ones(n);
  *ev = Vec::Ones(m);
  auto clip = [](double norm) {
    if (norm < 1e-4) return 1.0;
    return std::clamp(1.0 / std::sqrt(norm), 1e-4, 1e4);
  };
  Vec dcol(n), erow(m), d(n), e(m);
  for (int it = 0; it < iters; ++it) {
    dcol.setZero();
    erow.setZero();
    for (int k = 0; k < s.P.outerSize(); ++k) {
      for (SpMat::InnerIterator i(s.P, k); i; ++i) dcol[k] = std::max(dcol[k], std::fabs(i.value()));
    }
    for (int k = 0; k < s.A.outerSize(); ++k) {
      for (SpMat::InnerIterator i(s.A, k); i; ++i) {
        dcol[k] = std::max(dcol[k], std::fabs(i.value()));
        erow[i.row()] = std::max(erow[i.row()], std::fabs(i.value()));
      }
    }
    for (Eigen::Index j = 0; j < n; ++j) d[j] = clip(dcol[j]);
    for (Eigen::Index i = 0; i < m; ++i) e[i] = clip(erow[i]);
    s.P = d.asDiagonal() * s.P * d.asDiagonal();
    s.q = d.cwiseProduct(s.q);
    s.A = e.asDiagonal() * s.A * d.asDiagonal();
    for (Eigen::Index i = 0; i < m; ++i) {
      s.l[i] *= e[i];
      s.u[i] *= e[i];
    }
    *dv = dv->cwiseProduct(d);
    *ev = ev->cwiseProduct(e);
  }
  double mean_col = 0.0;
  for (int k = 0; k < s.P.outerSize(); ++k) {
    double c = 0.0;
    for (SpMat::InnerIterator i(s.P, k); i; ++i) c = std::max(c, std::fabs(i.value()));
    mean_col += c;
  }
  mean_col /= static_cast<double>(std::max<Eigen::Index>(n, 1));
  *cost = std::clamp(1.0 / std::max({mean_col, InfNorm(s.q), 1e-4}), 1e-4, 1e4);
  s.P *= *cost;
  s.q *= *cost;
  return s;
}

}  // namespace

namespace {

// LDLᵀ of a symmetric quasi-definite matrix with a fixed pattern: SuiteSparse AMD ordering and
// LDL factorisation (no pivoting: a quasi-definite matrix has an LDLᵀ factorisation under any
// symmetric permutation, Vanderbei 1995). The matrix is given in full symmetric CSC storage.
class LdlFactor {
 public:
  void Analyze(const SpMat& k) {
    n_ = static_cast<int>(k.rows());
    ap_.assign(k.outerIndexPtr(), k.outerIndexPtr() + n_ + 1);
    ai_.assign(k.innerIndexPtr(), k.innerIndexPtr() + k.nonZeros());
    perm_.resize(n_);
    pinv_.resize(n_);
    double control[AMD_CONTROL], info[AMD_INFO];
    amd_defaults(control);
    if (amd_order(n_, ap_.data(), ai_.data(), perm_.data(), control, info) < AMD_OK) {
      throw Error("sparse QP: AMD ordering of the KKT matrix failed");
    }
    lp_.resize(n_ + 1);
    parent_.resize(n_);
    lnz_.resize(n_);
    flag_.resize(n_);
    ldl_symbolic(n_, ap_.data(), ai_.data(), lp_.data(), parent_.data(), lnz_.data(), flag_.data(),
                 perm_.data(), pinv_.data());
    li_.resize(static_cast<std::size_t>(std::max(lp_[n_], 1)));
    lx_.resize(li_.size());
    d_.resize(n_);
    y_.resize(n_);
    pattern_.resize(n_);
    tmp_.resize(n_);
  }
  // Numeric factorisation of the matrix with the analysed pattern and these values.
  bool Factor(std::vector<double>* values) {
    const int r = ldl_numeric(n_, ap_.data(), ai_.data(), values->data(), lp_.data(), parent_.data(),
                              lnz_.data(), li_.data(), lx_.data(), d_.data(), y_.data(),
                              pattern_.data(), flag_.data(), perm_.data(), pinv_.data());
    return r == n_;
  }
  void Solve(const Vec& b, Vec* x) {
    ldl_perm(n_, tmp_.data(), const_cast<double*>(b.data()), perm_.data());
    ldl_lsolve(n_, tmp_.data(), lp_.data(), li_.data(), lx_.data());
    ldl_dsolve(n_, tmp_.data(), d_.data());
    ldl_ltsolve(n_, tmp_.data(), lp_.data(), li_.data(), lx_.data());
    x->resize(n_);
    ldl_permt(n_, x->data(), tmp_.data(), perm_.data());
  }

 private:
  int n_ = 0;
  std::vector<int> ap_, ai_, perm_, pinv_, lp_, parent_, lnz_, flag_, li_, pattern_;
  std::vector<double> lx_, d_, y_, tmp_;
};

// Index of entry (r, c) in a compressed column-major matrix (it must exist).
int EntryIndex(const SpMat& k, int r, int c) {
  const int* begin = k.innerIndexPtr() + k.outerIndexPtr()[c];
  const int* end = k.innerIndexPtr() + k.outerIndexPtr()[c + 1];
  const int* it = std::lower_bound(begin, end, r);
  GTOS_CHECK(it != end && *it == r, "KKT pattern entry missing");
  return static_cast<int>(it - k.innerIndexPtr());
}

// Primal-dual interior-point method (Mehrotra predictor-corrector) on the (equilibrated) QP.
// Rows with l = u are equalities A_E x = b; every other row with a finite bound gets slacks
// s_l = a x - l >= 0, s_u = u - a x >= 0 and duals z_l, z_u >= 0 (y = z_u - z_l). Each
// iteration factors the quasi-definite KKT matrix
//   [[P + A_Iᵀ D A_I + εI, A_Eᵀ], [A_E, -εI]],  D = z_l / s_l + z_u / s_u,
// once (LDL), solves it twice (predictor, corrector) with iterative refinement against the
// unregularised matrix. Returns false when it does not converge (infeasible or unbounded
// problems, which the caller then certifies with ADMM).
bool InteriorPoint(const SparseQp& qp, const SparseQpSettings& s, Vec* x_out, Vec* y_out,
                   int* iterations) {
  const int n = static_cast<int>(qp.P.rows()), m = static_cast<int>(qp.A.rows());
  std::vector<int> eq_rows;
  std::vector<char> hl(m, 0), hu(m, 0);
  for (int i = 0; i < m; ++i) {
    if (qp.l[i] == qp.u[i]) {
      eq_rows.push_back(i);
    } else {
      hl[i] = std::isfinite(qp.l[i]);
      hu[i] = std::isfinite(qp.u[i]);
    }
  }
  const int me = static_cast<int>(eq_rows.size());
  int nc = 0;
  for (int i = 0; i < m; ++i) nc += hl[i] + hu[i];
  // A_E and b.
  const Eigen::SparseMatrix<double, Eigen::RowMajor> ar = qp.A;
  std::vector<Eigen::Triplet<double>> te;
  Vec b(me);
  for (int e = 0; e < me; ++e) {
    const int i = eq_rows[e];
    b[e] = qp.l[i];
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(ar, i); it; ++it) {
      te.emplace_back(e, static_cast<int>(it.col()), it.value());
    }
  }
  SpMat ae(me, n);
  ae.setFromTriplets(te.begin(), te.end());
  const SpMat aet = ae.transpose();
  const SpMat at = qp.A.transpose();
  // KKT pattern (full symmetric): P, the diagonal, A_Iᵀ A_I, A_E and its transpose, -εI.
  const double reg = s.ipm_regularization;
  const int nk = n + me;
  std::vector<Eigen::Triplet<double>> tk;
  for (int c = 0; c < qp.P.outerSize(); ++c) {
    for (SpMat::InnerIterator it(qp.P, c); it; ++it) tk.emplace_back(static_cast<int>(it.row()), c, it.value());
  }
  for (int j = 0; j < n; ++j) tk.emplace_back(j, j, 0.0);
  for (int i = 0; i < m; ++i) {
    if (!hl[i] && !hu[i]) continue;
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator a(ar, i); a; ++a) {
      for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator c(ar, i); c; ++c) {
        tk.emplace_back(static_cast<int>(a.col()), static_cast<int>(c.col()), 0.0);
      }
    }
  }
  for (int c = 0; c < ae.outerSize(); ++c) {
    for (SpMat::InnerIterator it(ae, c); it; ++it) {
      tk.emplace_back(n + static_cast<int>(it.row()), c, it.value());
      tk.emplace_back(c, n + static_cast<int>(it.row()), it.value());
    }
  }
  for (int e = 0; e < me; ++e) tk.emplace_back(n + e, n + e, -reg);
  SpMat kkt(nk, nk);
  kkt.setFromTriplets(tk.begin(), tk.end());
  kkt.makeCompressed();
  const std::vector<double> base(kkt.valuePtr(), kkt.valuePtr() + kkt.nonZeros());
  std::vector<int> diag(n);
  for (int j = 0; j < n; ++j) diag[j] = EntryIndex(kkt, j, j);
  struct Contribution {
    int index, row;
    double coef;
  };
  std::vector<Contribution> contrib;
  for (int i = 0; i < m; ++i) {
    if (!hl[i] && !hu[i]) continue;
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator a(ar, i); a; ++a) {
      for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator c(ar, i); c; ++c) {
        contrib.push_back({EntryIndex(kkt, static_cast<int>(a.col()), static_cast<int>(c.col())), i,
                           a.value() * c.value()});
      }
    }
  }
  LdlFactor f;
  f.Analyze(kkt);
  std::vector<double> values(base.size());

  Vec x = Vec::Zero(n), ye = Vec::Zero(me);
  Vec sl = Vec::Ones(m), zl = Vec::Zero(m), su = Vec::Ones(m), zu = Vec::Zero(m);
  {
    const Vec ax = qp.A * x;
    for (int i = 0; i < m; ++i) {
      if (hl[i]) { sl[i] = std::max(ax[i] - qp.l[i], 1.0); zl[i] = 1.0; }
      if (hu[i]) { su[i] = std::max(qp.u[i] - ax[i], 1.0); zu[i] = 1.0; }
    }
  }
  Vec d(m), yi(m), rd(n), re(me), rl(m), ru(m), rcl(m), rcu(m), g(m), rhs(nk), sol(nk), res(nk);
  Vec dx(n), dye(me), dsl(m), dsu(m), dzl(m), dzu(m), w(m);
  const double q_norm = InfNorm(qp.q), b_norm = me > 0 ? InfNorm(b) : 0.0;
  // K_true v for the refinement: the unregularised Newton matrix.
  auto apply_true = [&](const Vec& v, Vec* out) {
    const Vec vx = v.head(n), vy = v.tail(me);
    Vec t = qp.A * vx;
    for (int i = 0; i < m; ++i) t[i] *= d[i];
    out->resize(nk);
    out->head(n) = qp.P * vx + at * t + aet * vy;
    out->tail(me) = ae * vx;
  };
  // One Newton direction for the residuals (rd, re, rl, ru, rcl, rcu).
  auto direction = [&] {
    for (int i = 0; i < m; ++i) {
      double gi = 0.0;
      if (hu[i]) gi += (-rcu[i] + zu[i] * ru[i]) / su[i];
      if (hl[i]) gi += (rcl[i] + zl[i] * rl[i]) / sl[i];
      g[i] = gi;
    }
    rhs.head(n) = -rd - at * g;
    rhs.tail(me) = -re;
    f.Solve(rhs, &sol);
    const double rhs_norm = std::max(InfNorm(rhs), 1e-300);
    for (int it = 0; it < s.ipm_refine; ++it) {
      apply_true(sol, &res);
      res = rhs - res;
      if (InfNorm(res) <= 1e-12 * rhs_norm) break;
      Vec corr;
      f.Solve(res, &corr);
      sol += corr;
    }
    dx = sol.head(n);
    dye = sol.tail(me);
    w = qp.A * dx;
    for (int i = 0; i < m; ++i) {
      dsl[i] = hl[i] ? w[i] + rl[i] : 0.0;
      dsu[i] = hu[i] ? -w[i] - ru[i] : 0.0;
      dzl[i] = hl[i] ? (-rcl[i] - zl[i] * dsl[i]) / sl[i] : 0.0;
      dzu[i] = hu[i] ? (-rcu[i] - zu[i] * dsu[i]) / su[i] : 0.0;
    }
  };
  auto max_step = [&] {
    double a = 1.0;
    for (int i = 0; i < m; ++i) {
      if (hl[i]) {
        if (dsl[i] < 0.0) a = std::min(a, -sl[i] / dsl[i]);
        if (dzl[i] < 0.0) a = std::min(a, -zl[i] / dzl[i]);
      }
      if (hu[i]) {
        if (dsu[i] < 0.0) a = std::min(a, -su[i] / dsu[i]);
        if (dzu[i] < 0.0) a = std::min(a, -zu[i] / dzu[i]);
      }
    }
    return a;
  };
  double best_merit = kInf;
  Vec best_x, best_ye, best_yi;
  // The best point seen, when it is within 1000x the tolerances.
  auto finish = [&] {
    if (!(best_merit <= 1e3)) return false;
    *x_out = best_x;
    y_out->setZero(m);
    for (int e = 0; e < me; ++e) (*y_out)[eq_rows[e]] = best_ye[e];
    for (int i = 0; i < m; ++i) if (hl[i] || hu[i]) (*y_out)[i] = best_yi[i];
    return true;
  };
  for (int k = 0; k < s.ipm_max_iter; ++k) {
    *iterations = k;
    const Vec ax = qp.A * x;
    for (int i = 0; i < m; ++i) yi[i] = hl[i] || hu[i] ? zu[i] - zl[i] : 0.0;
    rd = qp.P * x + qp.q + aet * ye + at * yi;
    re = ae * x - b;
    double rp = me > 0 ? InfNorm(re) : 0.0, gap = 0.0;
    for (int i = 0; i < m; ++i) {
      rl[i] = hl[i] ? ax[i] - sl[i] - qp.l[i] : 0.0;
      ru[i] = hu[i] ? ax[i] + su[i] - qp.u[i] : 0.0;
      rp = std::max({rp, std::fabs(rl[i]), std::fabs(ru[i])});
      gap += (hl[i] ? sl[i] * zl[i] : 0.0) + (hu[i] ? su[i] * zu[i] : 0.0);
    }
    const double mu = nc > 0 ? gap / nc : 0.0;
    const double x_norm = InfNorm(x);
    if (!std::isfinite(mu) || !std::isfinite(x_norm) || x_norm > 1e12) return finish();
    const double tol_p = s.ipm_eps * (1.0 + std::max(b_norm, InfNorm(ax)));
    const double tol_d = s.ipm_eps * (1.0 + q_norm);
    // How far from converged (<= 1: converged). Near the end the KKT matrix is as
    // ill-conditioned as double precision allows and the dual residual can stall or grow while
    // the gap still falls: the best point seen within 1000x the tolerances is then the answer.
    const double merit = std::max({rp / tol_p, InfNorm(rd) / tol_d, mu / s.ipm_eps});
    if (merit < best_merit) {
      best_merit = merit;
      best_x = x;
      best_ye = ye;
      best_yi = yi;
    }
    if (merit <= 1.0 || (best_merit <= 1e3 && merit > 10.0 * best_merit && mu <= s.ipm_eps)) {
      return finish();
    }
    for (int i = 0; i < m; ++i) d[i] = (hl[i] ? zl[i] / sl[i] : 0.0) + (hu[i] ? zu[i] / su[i] : 0.0);
    std::copy(base.begin(), base.end(), values.begin());
    for (int j = 0; j < n; ++j) values[diag[j]] += reg;
    for (const Contribution& c : contrib) values[c.index] += d[c.row] * c.coef;
    if (!f.Factor(&values)) return finish();
    // Predictor (affine scaling).
    for (int i = 0; i < m; ++i) {
      rcl[i] = hl[i] ? sl[i] * zl[i] : 0.0;
      rcu[i] = hu[i] ? su[i] * zu[i] : 0.0;
    }
    direction();
    double sigma = 0.0;
    if (nc > 0) {
      const double a = max_step();
      double gap_aff = 0.0;
      for (int i = 0; i < m; ++i) {
        if (hl[i]) gap_aff += (sl[i] + a * dsl[i]) * (zl[i] + a * dzl[i]);
        if (hu[i]) gap_aff += (su[i] + a * dsu[i]) * (zu[i] + a * dzu[i]);
      }
      sigma = std::pow(std::max(gap_aff, 0.0) / nc / mu, 3.0);
      // Corrector: second-order term and centring.
      for (int i = 0; i < m; ++i) {
        if (hl[i]) rcl[i] += dsl[i] * dzl[i] - sigma * mu;
        if (hu[i]) rcu[i] += dsu[i] * dzu[i] - sigma * mu;
      }
      direction();
    }
    const double a = nc > 0 ? std::min(1.0, 0.995 * max_step()) : 1.0;
    x += a * dx;
    ye += a * dye;
    for (int i = 0; i < m; ++i) {
      if (hl[i]) { sl[i] += a * dsl[i]; zl[i] += a * dzl[i]; }
      if (hu[i]) { su[i] += a * dsu[i]; zu[i] += a * dzu[i]; }
    }
  }
  return finish();
}

}  // namespace

SparseQpResult SolveSparseQp(const SparseQp& orig, const SparseQpSettings& s) {
  Validate(orig);
  Vec dv, ev;
  double cost = 1.0;
  const SparseQp qp = Equilibrate(orig, s.scaling_iterations, &dv, &ev, &cost);
  const Eigen::Index n = qp.P.rows(), m = qp.A.rows();
  SparseQpResult res;
  std::string ipm_note;
  if (s.method == QpMethod::kInteriorPoint) {
    Vec xs, ys;
    int ipm_iterations = 0;
    const bool ok = InteriorPoint(qp, s, &xs, &ys, &ipm_iterations);
    res.iterations = ipm_iterations;
    res.factorizations = ipm_iterations;
    if (ok) {
      res.method = QpMethod::kInteriorPoint;
      res.x = dv.cwiseProduct(xs);
      res.y = ev.cwiseProduct(ys) / cost;
      res.z = orig.A * res.x;
      QpKktResiduals(orig, res.x, res.y, &res);
      res.status = QpStatus::kSolved;
      return res;
    }
    // Not converged: infeasible, unbounded or numerically hard; ADMM decides (and certifies).
    ipm_note = "interior point did not converge in " + std::to_string(ipm_iterations) +
               " iterations; ";
  }
  res.method = QpMethod::kAdmm;
  const SpMat at = qp.A.transpose();
  // Per-row ρ: equalities stiffer, free rows soft (OSQP §5.2).
  Vec rho_scale(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const bool free_row = !std::isfinite(qp.l[i]) && !std::isfinite(qp.u[i]);
    rho_scale[i] = qp.l[i] == qp.u[i] ? 1e3 : (free_row ? 1e-6 / std::max(s.rho, 1e-12) : 1.0);
  }
  double rho = s.rho;
  Vec rv = rho * rho_scale;
  CholmodFactor f;
  auto refactor = [&] {
    const SpMat k = SpMat(qp.P + Identity(n, s.sigma) + SpMat(at * rv.asDiagonal() * qp.A));
    f.Factor(k);
    ++res.factorizations;
  };
  refactor();
  Vec x = Vec::Zero(n), z = Vec::Zero(m), y = Vec::Zero(m);
  Vec x_prev(n), y_prev(m), xt(n), zt(m), rhs(n), z_new(m), zr(m);
  res.status = QpStatus::kMaxIter;
  double rp = 0.0, rd = 0.0;
  // ADMM to a loose tolerance, then polish; when the polished active set is rejected, continue
  // ADMM (warm) to a 100x tighter tolerance and try again.
  double eps_abs = std::max(s.eps_abs, s.polish ? 1e-3 : s.eps_abs);
  double eps_rel = std::max(s.eps_rel, s.polish ? 1e-3 : s.eps_rel);
  int k = 0;
  int polish_attempts = 0;
  bool admm_done = false;
  // Each stage runs until its tolerance or its iteration budget; polishing (an active-set
  // Newton method) usually finishes from a rough ADMM point.
  int stage_budget = s.polish ? 300 : s.max_iter;
  while (true) {
    bool stage_converged = false;
    const int stage_end = std::min(s.max_iter, k + stage_budget);
    stage_budget *= 4;
    while (k < stage_end) {
      ++k;
      x_prev = x;
      y_prev = y;
      rhs = s.sigma * x - qp.q + at * (rv.cwiseProduct(z) - y);
      xt = f.Solve(rhs);
      zt = qp.A * xt;
      x = s.alpha * xt + (1.0 - s.alpha) * x_prev;
      zr = s.alpha * zt + (1.0 - s.alpha) * z;
      z_new = Project(zr + y.cwiseQuotient(rv), qp.l, qp.u);
      y = y + rv.cwiseProduct(zr - z_new);
      z = z_new;
      res.iterations = k;
      if (k % s.check_every != 0 && k != stage_end) continue;
      const Vec ax = qp.A * x, px = qp.P * x, aty = at * y;
      rp = InfNorm(ax - z);
      rd = InfNorm(px + qp.q + aty);
      const double sp = std::max(InfNorm(ax), InfNorm(z));
      const double sd = std::max({InfNorm(px), InfNorm(aty), InfNorm(qp.q)});
      if (rp <= eps_abs + eps_rel * sp && rd <= eps_abs + eps_rel * sd) {
        stage_converged = true;
        break;
      }
      // Primal infeasibility: δy with Aᵀδy ≈ 0 and uᵀ(δy)₊ + lᵀ(δy)₋ < 0.
      const Vec dy = y - y_prev;
      const double ndy = InfNorm(dy);
      if (ndy > 1e-12) {
        double support = 0.0;
        bool valid = true;
        for (Eigen::Index i = 0; i < m; ++i) {
          if (dy[i] > s.eps_pinf * ndy) {
            if (!std::isfinite(qp.u[i])) { valid = false; break; }
            support += qp.u[i] * dy[i];
          } else if (dy[i] < -s.eps_pinf * ndy) {
            if (!std::isfinite(qp.l[i])) { valid = false; break; }
            support += qp.l[i] * dy[i];
          }
        }
        if (valid && InfNorm(at * dy) <= s.eps_pinf * ndy && support < -s.eps_pinf * ndy) {
          res.status = QpStatus::kPrimalInfeasible;
          int worst = 0;
          for (Eigen::Index i = 0; i < m; ++i) {
            if (std::fabs(dy[i]) > std::fabs(dy[worst])) worst = static_cast<int>(i);
          }
          res.certificate_row = worst;
          res.message = "primal infeasible: certificate |A'dy| = " + std::to_string(InfNorm(at * dy) / ndy) +
                        " |dy|, support " + std::to_string(support / ndy) + " |dy| < 0";
          break;
        }
      }
      // Dual infeasibility: δx with Pδx ≈ 0, qᵀδx < 0, Aδx in the recession cone of [l, u].
      const Vec dx = x - x_prev;
      const double ndx = InfNorm(dx);
      if (ndx > 1e-12 && InfNorm(qp.P * dx) <= s.eps_dinf * ndx && qp.q.dot(dx) < -s.eps_dinf * ndx) {
        const Vec adx = qp.A * dx;
        bool cone = true;
        for (Eigen::Index i = 0; i < m && cone; ++i) {
          const double t = s.eps_dinf * ndx;
          if (std::isfinite(qp.u[i]) && adx[i] > t) cone = false;
          if (std::isfinite(qp.l[i]) && adx[i] < -t) cone = false;
        }
        if (cone) {
          res.status = QpStatus::kDualInfeasible;
          res.message = "dual infeasible (unbounded objective)";
          break;
        }
      }
      if (s.adaptive_rho) {
        const double ratio = std::sqrt((rp / std::max(sp, 1e-12)) / std::max(rd / std::max(sd, 1e-12), 1e-30));
        const double rho_new = std::clamp(rho * ratio, 1e-6, 1e6);
        if (rho_new > 5.0 * rho || rho_new < 0.2 * rho) {
          rho = rho_new;
          for (Eigen::Index i = 0; i < m; ++i) {
            const bool free_row = !std::isfinite(qp.l[i]) && !std::isfinite(qp.u[i]);
            rv[i] = free_row ? 1e-6 : rho * rho_scale[i];
          }
          refactor();
        }
      }
    }
    // Back to the original problem's variables: x = D x̄, y = E ȳ / c, z = E⁻¹ z̄.
    res.x = dv.cwiseProduct(x);
    res.y = ev.cwiseProduct(y) / cost;
    res.z = z.cwiseQuotient(ev);
    if (res.status == QpStatus::kPrimalInfeasible || res.status == QpStatus::kDualInfeasible) {
      return res;
    }
    QpKktResiduals(orig, res.x, res.y, &res);
    // Polish after the first stage and at the end only (each attempt factors up to
    // polish_rounds KKT matrices).
    const bool last_stage = k >= s.max_iter ||
                            (stage_converged && eps_abs <= s.eps_abs && eps_rel <= s.eps_rel);
    if (s.polish && (polish_attempts++ == 0 || last_stage) && Polish(orig, s, res.z, res.y, &res)) break;
    admm_done = stage_converged && eps_abs <= s.eps_abs && eps_rel <= s.eps_rel;
    if (admm_done || k >= s.max_iter) break;
    if (stage_converged) {
      eps_abs = std::max(s.eps_abs, 0.01 * eps_abs);
      eps_rel = std::max(s.eps_rel, 0.01 * eps_rel);
    }
  }
  const double tol = std::max(s.eps_abs, 1e-9) * 10.0;
  if (res.polished || (res.primal_residual <= tol && res.dual_residual <= tol)) {
    res.status = QpStatus::kSolved;
  } else if (std::max(res.primal_residual, res.dual_residual) < 1e-3) {
    res.status = QpStatus::kSolvedInaccurate;
    res.message = ipm_note + "ADMM stopped with primal residual " + std::to_string(res.primal_residual) +
                  ", dual residual " + std::to_string(res.dual_residual) + " (polishing failed)";
  } else {
    res.status = QpStatus::kMaxIter;
    res.message = ipm_note + "ADMM reached max_iter with primal residual " + std::to_string(rp) +
                  ", dual residual " + std::to_string(rd);
  }
  return res;
}

}  // namespace gtos
