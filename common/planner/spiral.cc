#include "common/planner/spiral.h"

#include <algorithm>
#include <cmath>

#include "common/core/angles.h"
#include "common/core/error.h"
#include "common/core/sincos.h"

namespace gtos {

namespace {

inline void Coefficients(double p0, double p1, double p2, double p3, double S, double* a, double* b, double* c,
                         double* d) {
  *a = p0;
  *b = (-5.5 * p0 + 9.0 * p1 - 4.5 * p2 + p3) / S;
  *c = (9.0 * p0 - 22.5 * p1 + 18.0 * p2 - 4.5 * p3) / (S * S);
  *d = (-4.5 * p0 + 13.5 * p1 - 13.5 * p2 + 4.5 * p3) / (S * S * S);
}

}  // namespace

void SpiralCoefficients(const Spiral& sp, double* a, double* b, double* c, double* d) {
  Coefficients(sp.p0, sp.p1, sp.p2, sp.p3, sp.s, a, b, c, d);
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

void SampleSpirals(std::span<const Spiral> sp, int n, double* x, double* y, double* theta, double* kappa,
                   double* s) {
  const int M = static_cast<int>(sp.size());
  GTOS_CHECK(M <= kMaxSpiralBatch && n >= 2 && n <= kMaxBatchSamples, "SampleSpirals: batch or sample count too large");
  // SampleSpiral's arithmetic (its one chunk: n - 1 <= 32 intervals) for M spirals side by side:
  // node headings node-major (node k of spiral m at k M + m), one SinCosBatch, per interval the
  // Simpson increments of all spirals, the running sums in interval order.
  constexpr int kMaxNodes = 2 * (kMaxBatchSamples - 1) + 1;
  double a[kMaxSpiralBatch], b[kMaxSpiralBatch], c[kMaxSpiralBatch], d[kMaxSpiralBatch], b2[kMaxSpiralBatch],
      c3[kMaxSpiralBatch], d4[kMaxSpiralBatch], step[kMaxSpiralBatch];
  double th[kMaxNodes * kMaxSpiralBatch], sn[kMaxNodes * kMaxSpiralBatch], cs[kMaxNodes * kMaxSpiralBatch];
  for (int m = 0; m < M; ++m) {
    Coefficients(sp[m].p0, sp[m].p1, sp[m].p2, sp[m].p3, sp[m].s, &a[m], &b[m], &c[m], &d[m]);
    b2[m] = b[m] / 2.0;
    c3[m] = c[m] / 3.0;
    d4[m] = d[m] / 4.0;
    step[m] = sp[m].s / (n - 1);
  }
  const int nodes = 2 * (n - 1) + 1;
  for (int u = 0; u < n; ++u) {  // even nodes 2u: s = u step
    for (int m = 0; m < M; ++m) {
      const double q = u * step[m];
      th[2 * u * M + m] = q * (a[m] + q * (b2[m] + q * (c3[m] + q * d4[m])));
    }
  }
  for (int u = 0; u + 1 < n; ++u) {  // odd nodes 2u + 1: the midpoint 0.5 (u step + (u + 1) step)
    for (int m = 0; m < M; ++m) {
      const double q = 0.5 * (u * step[m] + (u + 1) * step[m]);
      th[(2 * u + 1) * M + m] = q * (a[m] + q * (b2[m] + q * (c3[m] + q * d4[m])));
    }
  }
  SinCosBatch(th, sn, cs, nodes * M);
  double px[kMaxSpiralBatch], py[kMaxSpiralBatch];
  for (int m = 0; m < M; ++m) {
    px[m] = py[m] = 0.0;
    x[m * n] = y[m * n] = theta[m * n] = s[m * n] = 0.0;
    kappa[m * n] = a[m];
  }
  for (int u = 0; u + 1 < n; ++u) {
    const int i = u + 1;
    const double* c0 = cs + 2 * u * M;
    const double* s0 = sn + 2 * u * M;
    for (int m = 0; m < M; ++m) {
      px[m] += step[m] / 6.0 * (c0[m] + 4.0 * c0[M + m] + c0[2 * M + m]);
      py[m] += step[m] / 6.0 * (s0[m] + 4.0 * s0[M + m] + s0[2 * M + m]);
      const double s1 = i * step[m];
      x[m * n + i] = px[m];
      y[m * n + i] = py[m];
      theta[m * n + i] = th[(2 * u + 2) * M + m];
      kappa[m * n + i] = a[m] + s1 * (b[m] + s1 * (c[m] + s1 * d[m]));
      s[m * n + i] = s1;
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

constexpr int kNodes = 13;  // 12 Simpson intervals
constexpr int kMaxBatchSpirals = 3 * kMaxSpiralBatch;

// Spirals side by side (p3 kept: the solver's is 0, but the arithmetic is SpiralCoefficients').
struct SpiralSoa {
  double p0[kMaxBatchSpirals], p1[kMaxBatchSpirals], p2[kMaxBatchSpirals], p3[kMaxBatchSpirals], s[kMaxBatchSpirals];
  void Set(int i, const Spiral& q) {
    p0[i] = q.p0;
    p1[i] = q.p1;
    p2[i] = q.p2;
    p3[i] = q.p3;
    s[i] = q.s;
  }
  Spiral Get(int i) const { return Spiral{p0[i], p1[i], p2[i], p3[i], s[i]}; }
};

// SpiralEndPose (12 intervals) of spirals 0 .. M - 1 of `sp` at once, bit for bit: the same node
// headings (node-major: th[i M + m]), one SinCosBatch over all of them, and the M weighted sums
// side by side, each in node order.
void EndPoses12(const SpiralSoa& sp, int M, Pose2* out) {
  double a[kMaxBatchSpirals], b2[kMaxBatchSpirals], c3[kMaxBatchSpirals], d4[kMaxBatchSpirals],
      h[kMaxBatchSpirals];
  double th[kMaxBatchSpirals * kNodes], sn[kMaxBatchSpirals * kNodes], cs[kMaxBatchSpirals * kNodes];
  for (int m = 0; m < M; ++m) {
    double b, c, d;
    Coefficients(sp.p0[m], sp.p1[m], sp.p2[m], sp.p3[m], sp.s[m], &a[m], &b, &c, &d);
    b2[m] = b / 2.0;
    c3[m] = c / 3.0;
    d4[m] = d / 4.0;
    h[m] = sp.s[m] / (kNodes - 1);
  }
  for (int i = 0; i < kNodes; ++i) {
    for (int m = 0; m < M; ++m) {
      const double s = i * h[m];
      th[i * M + m] = s * (a[m] + s * (b2[m] + s * (c3[m] + s * d4[m])));
    }
  }
  SinCosBatch(th, sn, cs, M * kNodes);
  double sx[kMaxBatchSpirals], sy[kMaxBatchSpirals];
  for (int m = 0; m < M; ++m) sx[m] = sy[m] = 0.0;
  for (int i = 0; i < kNodes; ++i) {
    const double w = (i == 0 || i == kNodes - 1) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    for (int m = 0; m < M; ++m) {
      sx[m] += w * cs[i * M + m];
      sy[m] += w * sn[i * M + m];
    }
  }
  for (int m = 0; m < M; ++m) {
    const double S = sp.s[m];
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

// Status of a finished solve: tolerances, length, curvature bound.
void Finish(const Pose2& goal, const Spiral& sp, const double r[3], const SpiralSolveOptions& o,
            SpiralSolveResult* res) {
  const double dist = std::sqrt(goal.x * goal.x + goal.y * goal.y);
  res->spiral = sp;
  res->pos_error = std::sqrt(r[0] * r[0] + r[1] * r[1]);
  res->heading_error = std::fabs(r[2]);
  if (res->pos_error > o.pos_tol || res->heading_error > o.heading_tol) {
    res->status = SpiralStatus::kNoConvergence;
  } else if (!(sp.s > 0.0) || sp.s > o.max_length_ratio * std::max(dist, 1e-6)) {
    res->status = SpiralStatus::kBadLength;
  } else {
    // Curvature bound: check the cubic at a few points (its extremes lie in [0, S]);
    // SpiralCurvature's arithmetic, the coefficients computed once.
    double a, b, c, d;
    SpiralCoefficients(sp, &a, &b, &c, &d);
    double kmax = 0.0;
    for (int i = 0; i <= 12; ++i) {
      const double s = sp.s * i / 12.0;
      kmax = std::max(kmax, std::fabs(a + s * (b + s * (c + s * d))));
    }
    res->status = kmax > o.max_curvature ? SpiralStatus::kTooCurved : SpiralStatus::kOk;
  }
}

}  // namespace

void SolveSpirals(std::span<const Pose2> goals, std::span<const Spiral> inits, std::span<SpiralSolveResult> out,
                  const SpiralSolveOptions& o) {
  const int n = static_cast<int>(goals.size());
  GTOS_CHECK(n <= kMaxSpiralBatch && inits.size() == goals.size() && out.size() == goals.size(),
             "SolveSpirals: at most kMaxSpiralBatch goals, one init and one result each");
  // Per goal: Newton's method on (p1, p2, S) with a forward-difference Jacobian and a halving line
  // search. The goals advance in lockstep (an iteration, a line-search try at a time), and every
  // end pose of a step is computed in one EndPoses12 batch; each goal's arithmetic is the same as
  // when solved alone.
  Spiral sp[kMaxSpiralBatch];
  double r[kMaxSpiralBatch][3], f[kMaxSpiralBatch], dx[kMaxSpiralBatch][3], t[kMaxSpiralBatch];
  bool active[kMaxSpiralBatch], searching[kMaxSpiralBatch];
  SpiralSoa batch, start;
  Pose2 ends[kMaxBatchSpirals];
  int lane[kMaxBatchSpirals];
  for (int g = 0; g < n; ++g) {
    out[g] = SpiralSolveResult{};
    sp[g] = inits[g];
    sp[g].p3 = 0.0;
    active[g] = true;
    start.Set(g, sp[g]);
  }
  EndPoses12(start, n, ends);
  for (int g = 0; g < n; ++g) {
    Residual(goals[g], ends[g], r[g]);
    f[g] = Norm(r[g]);
  }
  for (int it = 0; it < o.max_iterations; ++it) {
    int m = 0;
    for (int g = 0; g < n; ++g) {
      if (!active[g]) continue;
      out[g].iterations = it;
      if (r[g][0] * r[g][0] + r[g][1] * r[g][1] <= o.pos_tol * o.pos_tol && std::fabs(r[g][2]) <= o.heading_tol) {
        active[g] = false;
        continue;
      }
      // Forward-difference Jacobian in (p1, p2, S): the three end poses in the batch.
      for (int k = 0; k < 3; ++k) {
        Spiral q = sp[g];
        double* v = k == 0 ? &q.p1 : (k == 1 ? &q.p2 : &q.s);
        *v += 1e-7 * std::max(1.0, std::fabs(*v));
        batch.Set(m + k, q);
      }
      lane[m / 3] = g;
      m += 3;
    }
    if (m == 0) break;
    EndPoses12(batch, m, ends);
    int searchers = 0;
    for (int u = 0; u < m / 3; ++u) {
      const int g = lane[u];
      double J[3][3];
      for (int k = 0; k < 3; ++k) {
        const double v = k == 0 ? sp[g].p1 : (k == 1 ? sp[g].p2 : sp[g].s);
        const double hk = 1e-7 * std::max(1.0, std::fabs(v));
        double rk[3];
        Residual(goals[g], ends[3 * u + k], rk);
        for (int i = 0; i < 3; ++i) J[i][k] = (rk[i] - r[g][i]) / hk;
      }
      searching[g] = Solve3(J, r[g], dx[g]);
      if (!searching[g]) {
        active[g] = false;
        continue;
      }
      t[g] = 1.0;
      ++searchers;
    }
    // Damped step: halve until the residual decreases (at most 12 tries).
    for (int ls = 0; ls < 12 && searchers > 0; ++ls) {
      int b = 0;
      for (int g = 0; g < n; ++g) {
        if (!active[g] || !searching[g]) continue;
        Spiral q = sp[g];
        q.p1 -= t[g] * dx[g][0];
        q.p2 -= t[g] * dx[g][1];
        q.s -= t[g] * dx[g][2];
        if (q.s > 1e-3) {
          batch.Set(b, q);
          lane[b++] = g;
        } else {
          t[g] *= 0.5;
        }
      }
      EndPoses12(batch, b, ends);
      for (int u = 0; u < b; ++u) {
        const int g = lane[u];
        double rq[3];
        Residual(goals[g], ends[u], rq);
        const double fq = Norm(rq);
        if (fq < f[g]) {
          sp[g] = batch.Get(u);
          std::copy(rq, rq + 3, r[g]);
          f[g] = fq;
          searching[g] = false;
          out[g].iterations = it + 1;
          --searchers;
        } else {
          t[g] *= 0.5;
        }
      }
    }
    for (int g = 0; g < n; ++g) {
      if (active[g] && searching[g]) active[g] = false;  // no decrease found
    }
  }
  for (int g = 0; g < n; ++g) Finish(goals[g], sp[g], r[g], o, &out[g]);
}

SpiralSolveResult SolveSpiral(const Pose2& goal, const Spiral& init, const SpiralSolveOptions& o) {
  SpiralSolveResult res;
  SolveSpirals(std::span<const Pose2>(&goal, 1), std::span<const Spiral>(&init, 1),
               std::span<SpiralSolveResult>(&res, 1), o);
  return res;
}

}  // namespace gtos
