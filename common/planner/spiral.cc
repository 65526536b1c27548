#include "common/planner/spiral.h"

#include <algorithm>
#include <cmath>

#include "common/core/angles.h"
#include "common/core/sincos.h"

namespace gtos {

void SpiralCoefficients(const Spiral& sp, double* a, double* b, double* c, double* d) {
  const double S = sp.s;
  *a = sp.p0;
  *b = (-5.5 * sp.p0 + 9.0 * sp.p1 - 4.5 * sp.p2 + sp.p3) / S;
  *c = (9.0 * sp.p0 - 22.5 * sp.p1 + 18.0 * sp.p2 - 4.5 * sp.p3) / (S * S);
  *d = (-4.5 * sp.p0 + 13.5 * sp.p1 - 13.5 * sp.p2 + 4.5 * sp.p3) / (S * S * S);
}

double SpiralCurvature(const Spiral& sp, double s) {
  double a, b, c, d;
  SpiralCoefficients(sp, &a, &b, &c, &d);
  return a + s * (b + s * (c + s * d));
}

double SpiralHeading(const Spiral& sp, double s) {
  double a, b, c, d;
  SpiralCoefficients(sp, &a, &b, &c, &d);
  return s * (a + s * (b / 2.0 + s * (c / 3.0 + s * d / 4.0)));
}

Pose2 SpiralEndPose(const Spiral& sp, int n) {
  double a, b, c, d;
  SpiralCoefficients(sp, &a, &b, &c, &d);
  const double b2 = b / 2.0, c3 = c / 3.0, d4 = d / 4.0;
  const double h = sp.s / n;
  double sx = 0.0, sy = 0.0;
  // The headings of a block of 16 nodes, their sines and cosines in one batch, then the weighted
  // sums in node order.
  constexpr int B = 16;
  for (int i0 = 0; i0 <= n; i0 += B) {
    double th[B], sn[B], cs[B];
    for (int j = 0; j < B; ++j) {
      const double s = (i0 + j) * h;
      th[j] = s * (a + s * (b2 + s * (c3 + s * d4)));
    }
    SinCosBatch(th, sn, cs, B);
    const int m = std::min(B, n + 1 - i0);
    for (int j = 0; j < m; ++j) {
      const int i = i0 + j;
      const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      sx += w * cs[j];
      sy += w * sn[j];
    }
  }
  Pose2 p;
  p.x = sx * h / 3.0;
  p.y = sy * h / 3.0;
  p.theta = sp.s * (a + sp.s * (b2 + sp.s * (c3 + sp.s * d4)));
  return p;
}

void SampleSpiral(const Spiral& sp, std::span<SpiralPoint> out) {
  const int n = static_cast<int>(out.size());
  double a, b, c, d;
  SpiralCoefficients(sp, &a, &b, &c, &d);
  const double b2 = b / 2.0, c3 = c / 3.0, d4 = d / 4.0;
  const double step = sp.s / (n - 1);
  out[0] = SpiralPoint{0.0, 0.0, 0.0, a, 0.0};
  // Simpson over each interval [s_{i-1}, s_i] with 2 sub-intervals. Per chunk of up to 32
  // intervals: the headings at the nodes (node 2m: s = m step, node 2m + 1: the midpoint
  // 0.5 ((m step) + (m + 1) step)), their sines and cosines in one batch, each interval's
  // increment, then the running sums in interval order.
  constexpr int kChunk = 32, kNodes = 2 * kChunk + 1;
  double th[kNodes + 7], sn[kNodes + 7], cs[kNodes + 7], ix[kChunk], iy[kChunk];
  double x = 0.0, y = 0.0;
  for (int i0 = 1; i0 < n; i0 += kChunk) {
    const int m = std::min(kChunk, n - i0);  // intervals i0 .. i0 + m - 1
    const int nodes = 2 * m + 1;
    // Even nodes 2i (i = i0 - 1 .. i0 + m - 1) at s = i step, odd nodes 2i + 1 at the midpoint
    // 0.5 (i step + (i + 1) step): node 2u of the chunk is even.
    for (int u = 0; u <= m; ++u) {
      const double s = (i0 - 1 + u) * step;
      th[2 * u] = s * (a + s * (b2 + s * (c3 + s * d4)));
    }
    for (int u = 0; u < m; ++u) {
      const int i = i0 - 1 + u;
      const double s = 0.5 * (i * step + (i + 1) * step);
      th[2 * u + 1] = s * (a + s * (b2 + s * (c3 + s * d4)));
    }
    SinCosBatch(th, sn, cs, nodes);
    for (int u = 0; u < m; ++u) {
      ix[u] = step / 6.0 * (cs[2 * u] + 4.0 * cs[2 * u + 1] + cs[2 * u + 2]);
      iy[u] = step / 6.0 * (sn[2 * u] + 4.0 * sn[2 * u + 1] + sn[2 * u + 2]);
    }
    for (int u = 0; u < m; ++u) {
      const int i = i0 + u;
      x += ix[u];
      y += iy[u];
      const double s1 = i * step;
      out[i] = SpiralPoint{x, y, th[2 * u + 2], a + s1 * (b + s1 * (c + s1 * d)), s1};
    }
  }
}

const char* SpiralStatusName(SpiralStatus s) {
  switch (s) {
    case SpiralStatus::kOk: return "ok";
    case SpiralStatus::kNoConvergence: return "no convergence";
    case SpiralStatus::kTooCurved: return "curvature above the car's limit";
    case SpiralStatus::kBadLength: return "length out of range";
  }
  return "?";
}

Spiral SpiralInitialGuess(const Pose2& goal, double kappa0) {
  const double d = std::hypot(goal.x, goal.y);
  const double th = goal.theta;
  Spiral sp;
  sp.p0 = kappa0;
  sp.p3 = 0.0;
  sp.s = d * (th * th / 5.0 + 1.0) + 2.0 * std::fabs(th) / 5.0;
  const double s = sp.s;
  // Quadratic curvature kappa(s) = kappa0 + a s + b s^2 with kappa(S) = 0 and heading th at S
  // (the Nagy & Kelly 2001 heuristic, its coefficients re-derived for kappa_f = 0).
  const double a = 6.0 * th / (s * s) - 4.0 * kappa0 / s;
  const double b = 3.0 * kappa0 / (s * s) - 6.0 * th / (s * s * s);
  sp.p1 = kappa0 + a * s / 3.0 + b * s * s / 9.0;
  sp.p2 = kappa0 + 2.0 * a * s / 3.0 + 4.0 * b * s * s / 9.0;
  return sp;
}

namespace {

// SpiralEndPose(sp[m]) (12 intervals) of M spirals at once, bit for bit: the same node headings,
// one SinCosBatch over all of them, and the M weighted sums side by side (each in node order).
template <int M>
void EndPoses12(const Spiral* sp, Pose2* out) {
  constexpr int n = 12, B = 16;
  double a[M], b2[M], c3[M], d4[M], h[M];
  double th[M * B], sn[M * B], cs[M * B];
  for (int m = 0; m < M; ++m) {
    double b, c, d;
    SpiralCoefficients(sp[m], &a[m], &b, &c, &d);
    b2[m] = b / 2.0;
    c3[m] = c / 3.0;
    d4[m] = d / 4.0;
    h[m] = sp[m].s / n;
    for (int j = 0; j < B; ++j) {
      const double s = j * h[m];
      th[m * B + j] = s * (a[m] + s * (b2[m] + s * (c3[m] + s * d4[m])));
    }
  }
  SinCosBatch(th, sn, cs, M * B);
  double sx[M], sy[M];
  for (int m = 0; m < M; ++m) sx[m] = sy[m] = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    for (int m = 0; m < M; ++m) {
      sx[m] += w * cs[m * B + i];
      sy[m] += w * sn[m * B + i];
    }
  }
  for (int m = 0; m < M; ++m) {
    const double S = sp[m].s;
    out[m].x = sx[m] * h[m] / 3.0;
    out[m].y = sy[m] * h[m] / 3.0;
    out[m].theta = S * (a[m] + S * (b2[m] + S * (c3[m] + S * d4[m])));
  }
}

void Residual(const Pose2& goal, const Pose2& e, double r[3]) {
  r[0] = e.x - goal.x;
  r[1] = e.y - goal.y;
  r[2] = e.theta - goal.theta;
}

void Residual(const Pose2& goal, const Spiral& sp, double r[3]) {
  Pose2 e;
  EndPoses12<1>(&sp, &e);
  Residual(goal, e, r);
}

double Norm(const double r[3]) { return r[0] * r[0] + r[1] * r[1] + r[2] * r[2]; }

bool Solve3(const double J[3][3], const double r[3], double dx[3]) {
  const double det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) -
                     J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                     J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
  if (!(std::fabs(det) > 1e-14)) return false;
  for (int k = 0; k < 3; ++k) {
    double M[3][3];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) M[i][j] = j == k ? r[i] : J[i][j];
    }
    dx[k] = (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
             M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
             M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0])) / det;
  }
  return true;
}

}  // namespace

SpiralSolveResult SolveSpiral(const Pose2& goal, const Spiral& init, const SpiralSolveOptions& o) {
  SpiralSolveResult res;
  Spiral sp = init;
  sp.p3 = 0.0;
  const double dist = std::sqrt(goal.x * goal.x + goal.y * goal.y);
  double r[3];
  Residual(goal, sp, r);
  double f = Norm(r);
  for (int it = 0; it < o.max_iterations; ++it) {
    res.iterations = it;
    if (r[0] * r[0] + r[1] * r[1] <= o.pos_tol * o.pos_tol && std::fabs(r[2]) <= o.heading_tol) break;
    // Forward-difference Jacobian in (p1, p2, S): the three end poses in one batch.
    double J[3][3];
    Spiral fd[3] = {sp, sp, sp};
    double hk[3];
    for (int k = 0; k < 3; ++k) {
      double* v = k == 0 ? &fd[k].p1 : (k == 1 ? &fd[k].p2 : &fd[k].s);
      hk[k] = 1e-7 * std::max(1.0, std::fabs(*v));
      *v += hk[k];
    }
    Pose2 ek[3];
    EndPoses12<3>(fd, ek);
    for (int k = 0; k < 3; ++k) {
      double rk[3];
      Residual(goal, ek[k], rk);
      for (int i = 0; i < 3; ++i) J[i][k] = (rk[i] - r[i]) / hk[k];
    }
    double dx[3];
    if (!Solve3(J, r, dx)) break;
    // Damped step: halve until the residual decreases.
    double t = 1.0;
    bool improved = false;
    for (int ls = 0; ls < 12; ++ls) {
      Spiral q = sp;
      q.p1 -= t * dx[0];
      q.p2 -= t * dx[1];
      q.s -= t * dx[2];
      if (q.s > 1e-3) {
        double rq[3];
        Residual(goal, q, rq);
        const double fq = Norm(rq);
        if (fq < f) {
          sp = q;
          std::copy(rq, rq + 3, r);
          f = fq;
          improved = true;
          break;
        }
      }
      t *= 0.5;
    }
    if (!improved) break;
    res.iterations = it + 1;
  }
  res.spiral = sp;
  res.pos_error = std::sqrt(r[0] * r[0] + r[1] * r[1]);
  res.heading_error = std::fabs(r[2]);
  if (res.pos_error > o.pos_tol || res.heading_error > o.heading_tol) {
    res.status = SpiralStatus::kNoConvergence;
  } else if (!(sp.s > 0.0) || sp.s > o.max_length_ratio * std::max(dist, 1e-6)) {
    res.status = SpiralStatus::kBadLength;
  } else {
    // Curvature bound: check the cubic at a few points (its extremes lie in [0, S]).
    // (SpiralCurvature's arithmetic, the coefficients computed once.)
    double a, b, c, d;
    SpiralCoefficients(sp, &a, &b, &c, &d);
    double kmax = 0.0;
    for (int i = 0; i <= 12; ++i) {
      const double s = sp.s * i / 12.0;
      kmax = std::max(kmax, std::fabs(a + s * (b + s * (c + s * d))));
    }
    res.status = kmax > o.max_curvature ? SpiralStatus::kTooCurved : SpiralStatus::kOk;
  }
  return res;
}

}  // namespace gtos
