#include "common/raceline/min_curvature.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "common/core/angles.h"
#include "common/core/error.h"
#include "common/io/atomic_file.h"
#include "common/raceline/closed_spline.h"

namespace gtos {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Extra clearance demanded at the knots, so that the spline between knots (0.4 m apart, bending
// at most ~1/m) keeps the margin: the chord sag is h²κ/8 ≈ 0.02 m at worst, mostly much less.
constexpr double kKnotSlack = 0.015;
// The same at the segments' midpoints, which are constrained too (QP rows linear in α and D̂):
// the spline between a knot and a midpoint (0.2 m) sags by at most ~0.005 m.
constexpr double kMidSlack = 0.005;
// An iterate counts as keeping the clearance when no point between its knots is closer to a wall
// than the clearance by more than this (the map's pixels make the wall distance itself jump).
constexpr double kClearTol = 0.003;
// Cost per rad/m by which a knot's linearised curvature exceeds the limit (QP units: the
// objective's residuals are O(κ), their gradients O(1); 100 keeps the penalty exact).
constexpr double kElasticPenalty = 100.0;
// Sampling step (m) of the summed squared curvature, the same as EvaluateLine's default.
constexpr double kMetricStep = 0.1;

void LeftNormals(const ClosedCubicSpline& sp, std::vector<double>* nx, std::vector<double>* ny) {
  const int n = sp.size();
  nx->resize(n);
  ny->resize(n);
  for (int i = 0; i < n; ++i) {
    const double l = std::hypot(sp.dx()[i], sp.dy()[i]);
    GTOS_CHECK(l > 0.0, "degenerate spline tangent");
    (*nx)[i] = -sp.dy()[i] / l;
    (*ny)[i] = sp.dx()[i] / l;
  }
}

}  // namespace

void MinCurvatureOptions::Validate() const {
  auto bad = [](const char* f, const char* why) {
    throw Error(std::string("race line options: '") + f + "' " + why);
  };
  if (!(step >= 0.05 && step <= 5.0)) bad("step", "must be in [0.05, 5] m");
  if (!(safety_margin >= 0.0 && safety_margin <= 2.0)) bad("safety_margin", "must be in [0, 2] m");
  if (!(curvature_limit > 0.0)) bad("curvature_limit", "must be > 0 rad/m");
  if (iters_exact < 1) bad("iters_exact", "must be >= 1");
  if (iters_min < 1 || iters_max < iters_min) bad("iters_min/iters_max", "need 1 <= iters_min <= iters_max");
  if (!(curvature_error_allowed > 0.0)) bad("curvature_error_allowed", "must be > 0 rad/m");
  if (!(corridor_search > 0.0)) bad("corridor_search", "must be > 0 m");
  if (!(trust_region > 0.0)) bad("trust_region", "must be > 0 m");
  if (!(length_weight <= 10.0)) bad("length_weight", "must be <= 10 1/m^2 (< 0: automatic)");
  if (!(trust_region_max >= trust_region)) bad("trust_region_max", "must be >= trust_region");
  if (!(output_step >= 0.01 && output_step <= 2.0)) bad("output_step", "must be in [0.01, 2] m");
}

MinCurvatureQpOutput SolveMinCurvatureQp(const MinCurvatureQpInput& in,
                                         const SparseQpSettings& settings) {
  const int n = static_cast<int>(in.x.size());
  if (n < 4 || in.y.size() != in.x.size() || in.lo.size() != in.x.size() ||
      in.hi.size() != in.x.size() || in.mid_lo.size() != in.mid_hi.size() ||
      (!in.mid_lo.empty() && in.mid_lo.size() != in.x.size())) {
    throw Error("min-curvature QP: needs >= 4 reference points with x, y, lo, hi (and mid_lo, "
                "mid_hi when given) of equal size");
  }
  const ClosedCubicSpline ref(in.x, in.y);
  MinCurvatureQpOutput out;
  LeftNormals(ref, &out.nx, &out.ny);
  double len = 0.0;
  for (int i = 0; i < n; ++i) len += std::hypot(in.x[(i + 1) % n] - in.x[i], in.y[(i + 1) % n] - in.y[i]);
  const double h = len / n;  // variable scaling only: D̂ = D / h, M̂ = M / h²
  // Unknown blocks.
  // With the weighted objective the curvature limit is elastic: |κ_i| <= limit + e_i, e_i >= 0,
  // at the cost kElasticPenalty · Σ e_i (an exact L1 penalty: e = 0 whenever some line in the
  // corridor and trust region keeps the limit). A hard limit would make a trust-region step from
  // a sharper reference infeasible although later steps could reach it; the caller checks the
  // final line against the limit.
  const bool limit_rows = in.arc_length_weighted && in.curvature_limit < 1e6;
  const int kA = 0, kDx = n, kDy = 2 * n, kMx = 3 * n, kMy = 4 * n, kK = 5 * n, kE = 6 * n;
  const int nv = limit_rows ? 7 * n : 6 * n;
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<std::size_t>(n) * 30);
  std::vector<double> l, u;
  l.reserve(8 * n);
  u.reserve(8 * n);
  int row = 0;
  auto add_row = [&](double lo, double hi) {
    l.push_back(lo);
    u.push_back(hi);
    return row++;
  };
  // α bounds as one-sided rows (a contradiction lo > hi is then certified by the solver).
  for (int i = 0; i < n; ++i) t.emplace_back(add_row(in.lo[i], kInf), kA + i, 1.0);
  for (int i = 0; i < n; ++i) t.emplace_back(add_row(-kInf, in.hi[i]), kA + i, 1.0);
  // Segment midpoints: P(½) = (p_i + p_{i+1})/2 + h (D̂_i − D̂_{i+1})/8; its shift along the
  // reference's normal at the midpoint (linear in α and D̂) within [mid_lo, mid_hi].
  if (!in.mid_lo.empty()) {
    for (int i = 0; i < n; ++i) {
      const int j = (i + 1) % n;
      double d1x, d1y;
      ref.Eval(i, 0.5, nullptr, nullptr, &d1x, &d1y, nullptr, nullptr);
      const double dl = std::hypot(d1x, d1y);
      const double mx = -d1y / dl, my = d1x / dl;
      const double off = 0.125 * (mx * (ref.dx()[i] - ref.dx()[j]) + my * (ref.dy()[i] - ref.dy()[j]));
      const int q = add_row(in.mid_lo[i] + off, in.mid_hi[i] + off);
      t.emplace_back(q, kA + i, 0.5 * (mx * out.nx[i] + my * out.ny[i]));
      t.emplace_back(q, kA + j, 0.5 * (mx * out.nx[j] + my * out.ny[j]));
      t.emplace_back(q, kDx + i, 0.125 * h * mx);
      t.emplace_back(q, kDy + i, 0.125 * h * my);
      t.emplace_back(q, kDx + j, -0.125 * h * mx);
      t.emplace_back(q, kDy + j, -0.125 * h * my);
    }
  }
  // Spline equations per coordinate: D̂ rows scaled by 1/(3h)·h, M̂ rows by h/6.
  for (int c = 0; c < 2; ++c) {
    const std::vector<double>& r = c == 0 ? in.x : in.y;
    const std::vector<double>& nn = c == 0 ? out.nx : out.ny;
    const int kD = c == 0 ? kDx : kDy, kM = c == 0 ? kMx : kMy;
    for (int i = 0; i < n; ++i) {
      const int a = (i + n - 1) % n, b = (i + 1) % n;
      const double rhs = (r[b] - r[a]) / h;
      const int q = add_row(rhs, rhs);
      t.emplace_back(q, kD + a, 1.0 / 3.0);
      t.emplace_back(q, kD + i, 4.0 / 3.0);
      t.emplace_back(q, kD + b, 1.0 / 3.0);
      t.emplace_back(q, kA + b, -nn[b] / h);
      t.emplace_back(q, kA + a, nn[a] / h);
    }
    for (int i = 0; i < n; ++i) {
      const int a = (i + n - 1) % n, b = (i + 1) % n;
      const double rhs = (r[b] - 2.0 * r[i] + r[a]) / h;
      const int q = add_row(rhs, rhs);
      t.emplace_back(q, kM + a, h / 6.0);
      t.emplace_back(q, kM + i, 4.0 * h / 6.0);
      t.emplace_back(q, kM + b, h / 6.0);
      t.emplace_back(q, kA + b, -nn[b] / h);
      t.emplace_back(q, kA + i, 2.0 * nn[i] / h);
      t.emplace_back(q, kA + a, -nn[a] / h);
    }
  }
  // Linearised curvature at the reference, κ ≈ κ0 + ∇κ·((D̂, M̂)_i − (D̂0, M̂0)_i).
  // Unweighted: the objective variable is κ_i itself, Σ κ_i² (TUM's objective, the curvature at
  // equally spaced knots), and |κ_i| <= limit bounds it. Arc-length weighted: the objective
  // variable is r_i = κ_i |D̂_i|^{1/2} = num_i / s_i^{5/4} (linearised the same way), so that
  // Σ r_i² ≈ (1/h) ∫ κ² ds also after the step has stretched or shortened the segments; the
  // curvature limit is then a row of its own on the linearised κ.
  std::vector<double> k0v(n), k_off(n), g_a(n), g_b(n), g_c(n), g_d(n);
  for (int i = 0; i < n; ++i) {
    const double a = ref.dx()[i] / h, b = ref.dy()[i] / h;
    const double c = ref.ddx()[i] / (h * h), d = ref.ddy()[i] / (h * h);
    const double s = a * a + b * b, den = s * std::sqrt(s), num = a * d - b * c;
    const double k0 = num / den;
    const double ga = in.frozen_tangent ? 0.0 : d / den - 3.0 * a * num / (den * s);
    const double gb = in.frozen_tangent ? 0.0 : -c / den - 3.0 * b * num / (den * s);
    const double gc = -b / den, gd = a / den;
    k0v[i] = k0;
    k_off[i] = ga * a + gb * b + gc * c + gd * d;
    g_a[i] = ga;
    g_b[i] = gb;
    g_c[i] = gc;
    g_d[i] = gd;
    double r0 = k0, ra = ga, rb = gb, rc = gc, rd = gd;
    if (in.arc_length_weighted) {
      const double s54 = std::pow(s, 1.25), s94 = s54 * s;
      r0 = num / s54;
      ra = d / s54 - 2.5 * a * num / s94;
      rb = -c / s54 - 2.5 * b * num / s94;
      rc = -b / s54;
      rd = a / s54;
    }
    out.model_objective_at_zero += r0 * r0;
    const double rhs = r0 - (ra * a + rb * b + rc * c + rd * d);
    const int q = add_row(rhs, rhs);
    t.emplace_back(q, kK + i, 1.0);
    t.emplace_back(q, kDx + i, -ra);
    t.emplace_back(q, kDy + i, -rb);
    t.emplace_back(q, kMx + i, -rc);
    t.emplace_back(q, kMy + i, -rd);
  }
  for (int i = 0; i < n; ++i) {
    if (!in.arc_length_weighted) {
      t.emplace_back(add_row(-in.curvature_limit, in.curvature_limit), kK + i, 1.0);
    } else if (limit_rows) {
      const double off = k_off[i] - k0v[i];
      for (int side = -1; side <= 1; side += 2) {  // κ_i - e_i <= limit, κ_i + e_i >= -limit
        const int q = side > 0 ? add_row(-kInf, in.curvature_limit + off)
                               : add_row(-in.curvature_limit + off, kInf);
        t.emplace_back(q, kDx + i, g_a[i]);
        t.emplace_back(q, kDy + i, g_b[i]);
        t.emplace_back(q, kMx + i, g_c[i]);
        t.emplace_back(q, kMy + i, g_d[i]);
        t.emplace_back(q, kE + i, -static_cast<double>(side));
      }
      t.emplace_back(add_row(0.0, kInf), kE + i, 1.0);
    }
  }

  SparseQp& qp = out.problem;
  qp.A.resize(row, nv);
  qp.A.setFromTriplets(t.begin(), t.end());
  qp.l = Eigen::Map<const Eigen::VectorXd>(l.data(), row);
  qp.u = Eigen::Map<const Eigen::VectorXd>(u.data(), row);
  qp.q = Eigen::VectorXd::Zero(nv);
  for (int i = 0; i < n && limit_rows; ++i) qp.q[kE + i] = kElasticPenalty;
  std::vector<Eigen::Triplet<double>> pt;
  for (int i = 0; i < n; ++i) pt.emplace_back(kK + i, kK + i, 2.0);  // ½ xᵀPx = Σ κ²
  // Length term w Σ_i |D̂_i| (= w L / h), to second order about the reference: gradient w u,
  // Hessian w (I − u uᵀ) / |D̂0| (u = D̂0 / |D̂0|; PSD).
  if (in.length_weight > 0.0) {
    for (int i = 0; i < n; ++i) {
      const double a = ref.dx()[i] / h, b = ref.dy()[i] / h, dl = std::hypot(a, b);
      const double ux = a / dl, uy = b / dl, w = in.length_weight;
      qp.q[kDx + i] += w * ux;
      qp.q[kDy + i] += w * uy;
      pt.emplace_back(kDx + i, kDx + i, w * (1.0 - ux * ux) / dl);
      pt.emplace_back(kDy + i, kDy + i, w * (1.0 - uy * uy) / dl);
      pt.emplace_back(kDx + i, kDy + i, -w * ux * uy / dl);
      pt.emplace_back(kDy + i, kDx + i, -w * ux * uy / dl);
      out.model_objective_at_zero += w * dl;
    }
  }
  qp.P.resize(nv, nv);
  qp.P.setFromTriplets(pt.begin(), pt.end());
  out.qp = SolveSparseQp(qp, settings);
  if (out.qp.status == QpStatus::kPrimalInfeasible || out.qp.status == QpStatus::kDualInfeasible) {
    return out;
  }
  out.alpha.resize(n);
  out.kappa_lin.resize(n);
  std::vector<double> px(n), py(n);
  for (int i = 0; i < n; ++i) {
    out.alpha[i] = out.qp.x[kA + i];
    const Eigen::VectorXd& x = out.qp.x;
    out.kappa_lin[i] = in.arc_length_weighted
                           ? k0v[i] - k_off[i] + g_a[i] * x[kDx + i] + g_b[i] * x[kDy + i] +
                                 g_c[i] * x[kMx + i] + g_d[i] * x[kMy + i]
                           : x[kK + i];
    px[i] = in.x[i] + out.alpha[i] * out.nx[i];
    py[i] = in.y[i] + out.alpha[i] * out.ny[i];
  }
  const ClosedCubicSpline shifted(px, py);
  out.kappa_true.resize(n);
  out.curvature_error = 0.0;
  for (int i = 0; i < n; ++i) {
    out.kappa_true[i] = shifted.KnotCurvature(i);
    out.curvature_error = std::max(out.curvature_error, std::fabs(out.kappa_true[i] - out.kappa_lin[i]));
  }
  return out;
}

double ExactWallDistance(const OccupancyMap& map, double x, double y, double* wx, double* wy) {
  const std::int64_t idx = map.CellIndex(x, y);
  if (idx == map.sentinel_index()) return 0.0;
  double gx, gy;
  map.WorldToGrid(x, y, &gx, &gy);
  const double rc = static_cast<double>(map.DistanceCells(idx)) + 1.5;
  const int w = map.width(), hgt = map.height();
  const int c0 = std::max(0, static_cast<int>(std::floor(gx - rc)));
  const int c1 = std::min(w - 1, static_cast<int>(std::floor(gx + rc)));
  const int r0 = std::max(0, static_cast<int>(std::floor(gy - rc)));
  const int r1 = std::min(hgt - 1, static_cast<int>(std::floor(gy + rc)));
  double best = rc * rc, bgx = gx, bgy = gy;
  const std::uint8_t* occ = map.occupied();
  for (int r = r0; r <= r1; ++r) {
    const double dy = r + 0.5 - gy;
    if (dy * dy >= best) continue;
    const std::uint8_t* rowp = occ + static_cast<std::int64_t>(r) * w;
    for (int c = c0; c <= c1; ++c) {
      if (!rowp[c]) continue;
      const double dx = c + 0.5 - gx;
      if (dx * dx + dy * dy < best) {
        best = dx * dx + dy * dy;
        bgx = c + 0.5;
        bgy = r + 0.5;
      }
    }
  }
  if (wx && wy) map.GridToWorld(bgx, bgy, wx, wy);
  return std::sqrt(best) * map.resolution();
}

void CorridorBounds(const TrackModel& track, double x, double y, double nx, double ny,
                    double clearance, double search, double* lo, double* hi) {
  const OccupancyMap& map = track.map();
  const double res = map.resolution();
  const double st = 0.25 * res;
  // Clearance at shift a, or -1 outside the corridor.
  auto clear_at = [&](double a) {
    const double px = x + a * nx, py = y + a * ny;
    if (!track.InCorridor(px, py)) return -1.0;
    const double cheap = map.DistanceMetres(px, py);
    if (cheap - 0.75 * res >= clearance) return cheap;  // the exact value is at least clearance
    return ExactWallDistance(map, px, py);
  };
  const int jmax = static_cast<int>(std::ceil(search / st));
  // Walk each side until the corridor ends; remember the feasible samples.
  int pos_end = 0, neg_end = 0;  // last index inside the corridor on each side
  double best = -1.0;
  int first_ok = jmax + 1;       // smallest |j| with clearance, signed index below
  int first_ok_signed = 0;
  const double c0 = clear_at(0.0);
  best = std::max(best, c0);
  if (c0 >= clearance) first_ok = 0;
  for (int side = 1; side >= -1; side -= 2) {
    int j = 1;
    for (; j <= jmax; ++j) {
      const double c = clear_at(side * j * st);
      if (c < 0.0) break;
      best = std::max(best, c);
      if (c >= clearance && j < first_ok) {
        first_ok = j;
        first_ok_signed = side * j;
      }
    }
    (side > 0 ? pos_end : neg_end) = j - 1;
  }
  if (first_ok > jmax) {
    const double gap = clearance - std::max(best, 0.0);
    *lo = gap;
    *hi = -gap;
    return;
  }
  auto ok = [&](double a) { return clear_at(a) >= clearance; };
  // Expand the feasible run around first_ok_signed in both directions, then refine each end.
  auto run_end = [&](int start, int dir, int limit) {
    int j = start;
    while (dir * (j + dir) <= limit && ok((j + dir) * st)) j += dir;
    double good = j * st, badv = (j + dir) * st;
    for (int b = 0; b < 6; ++b) {
      const double mid = 0.5 * (good + badv);
      if (ok(mid)) good = mid; else badv = mid;
    }
    return good;
  };
  *hi = run_end(first_ok_signed, +1, pos_end);
  *lo = run_end(first_ok_signed, -1, neg_end);
}

void ValidateCenterlineForOptimization(const Centerline& c, const std::string& where) {
  const int n = c.line.size();
  if (n < 10) {
    throw Error(where + ": the centerline has " + std::to_string(n) +
                " points; the race line optimizer needs at least 10 (a closed loop sampled every "
                "~0.4 m)");
  }
  const auto& x = c.line.x();
  const auto& y = c.line.y();
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
      throw Error(where + ": centerline point " + std::to_string(i) + " is not finite");
    }
  }
  for (std::size_t i = 0; i < c.w_right.size() || i < c.w_left.size(); ++i) {
    const double wr = i < c.w_right.size() ? c.w_right[i] : 0.0;
    const double wl = i < c.w_left.size() ? c.w_left[i] : 0.0;
    if (!std::isfinite(wr) || !std::isfinite(wl) || wr < 0.0 || wl < 0.0) {
      throw Error(where + ": track width of centerline point " + std::to_string(i) +
                  " is not a finite non-negative number (fix w_tr_right_m / w_tr_left_m)");
    }
  }
  // Open loop: the closing segment (last -> first point) far longer than the typical spacing.
  std::vector<double> seg(n);
  for (int i = 0; i < n; ++i) seg[i] = std::hypot(x[(i + 1) % n] - x[i], y[(i + 1) % n] - y[i]);
  std::vector<double> sorted(seg.begin(), seg.end() - 1);
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
  const double median = sorted[sorted.size() / 2];
  if (seg[n - 1] > 5.0 * median) {
    char buf[200];
    std::snprintf(buf, sizeof(buf), "%.2f m from the first (spacing %.2f m)", seg[n - 1], median);
    throw Error(where + ": the centerline is open: its last point is " + buf +
                "; a track must be a closed loop (add the missing points)");
  }
}

MinCurvatureResult OptimizeMinCurvature(const TrackModel& track, const VehicleParams& params,
                                        const MinCurvatureOptions& o,
                                        const VelocityProfileOptions& profile) {
  o.Validate();
  params.Validate();
  const std::string where = track.files().centerline_csv.empty()
                                ? track.name()
                                : track.files().centerline_csv.string();
  ValidateCenterlineForOptimization(track.centerline(), where);
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  MinCurvatureResult res;
  res.clearance = 0.5 * params.width + o.safety_margin;
  if (o.length_weight >= 0.0) {
    res.length_weight = o.length_weight;
  } else {
    if (!(profile.v_cap > 0.0)) throw Error("velocity profile: 'v_cap' must be > 0");
    const double kappa_cap = profile.friction_scale * params.mu * params.g / (profile.v_cap * profile.v_cap);
    res.length_weight = 2.0 * kappa_cap * kappa_cap;
  }
  ClosedCubicSpline::Samples ref =
      ClosedCubicSpline(track.centerline().line.x(), track.centerline().line.y()).SampleEqualArc(o.step);
  std::vector<double> px, py;
  MinCurvatureQpInput in;
  in.curvature_limit = o.curvature_limit;
  // Extra clearance per knot: kKnotSlack, raised where the spline between two knots came closer
  // to a wall than the clearance (the QP constrains the knots only).
  std::vector<double> slack_l(ref.x.size(), kKnotSlack), slack_r(ref.x.size(), kKnotSlack), slack_tmp;
  auto remap_slack = [&](int n) {
    for (std::vector<double>* sl : {&slack_l, &slack_r}) {
      if (static_cast<int>(sl->size()) == n) continue;  // re-sampling changed the count: map by index
      slack_tmp.resize(n);
      for (int i = 0; i < n; ++i) {
        slack_tmp[i] = (*sl)[std::min(sl->size() - 1, static_cast<std::size_t>(
            static_cast<double>(i) * static_cast<double>(sl->size()) / n))];
      }
      sl->swap(slack_tmp);
    }
  };
  // Corridor bounds of the reference (with the knots' slack), then the trust region |α| <= delta
  // (delta <= 0: none). Returns whether α = 0 lies within the corridor bounds.
  auto set_bounds = [&](double delta) {
    const int n = static_cast<int>(ref.x.size());
    in.x = ref.x;
    in.y = ref.y;
    in.lo.resize(n);
    in.hi.resize(n);
    const ClosedCubicSpline sp(ref.x, ref.y);
    std::vector<double> nx, ny;
    LeftNormals(sp, &nx, &ny);
    bool zero_ok = true;
    in.mid_lo.resize(n);
    in.mid_hi.resize(n);
    for (int i = 0; i < n; ++i) {
      // The segment's midpoint on the reference, with the slack of its two knots.
      const int j = (i + 1) % n;
      double mx, my, d1x, d1y;
      sp.Eval(i, 0.5, &mx, &my, &d1x, &d1y, nullptr, nullptr);
      const double l = std::hypot(d1x, d1y);
      const double sl = std::max(slack_l[i], slack_l[j]) - kKnotSlack + kMidSlack;
      const double sr = std::max(slack_r[i], slack_r[j]) - kKnotSlack + kMidSlack;
      const double common = std::min(sl, sr);
      CorridorBounds(track, mx, my, -d1y / l, d1x / l, res.clearance + common, o.corridor_search,
                     &in.mid_lo[i], &in.mid_hi[i]);
      if (in.mid_lo[i] <= in.mid_hi[i]) {
        in.mid_hi[i] -= sl - common;
        in.mid_lo[i] += sr - common;
        if (in.mid_lo[i] > in.mid_hi[i]) in.mid_lo[i] = in.mid_hi[i] = 0.5 * (in.mid_lo[i] + in.mid_hi[i]);
      }
      if (in.mid_lo[i] > in.mid_hi[i]) {  // no room here: the knots' rows report it
        in.mid_lo[i] = -kInf;
        in.mid_hi[i] = kInf;
      } else if (delta > 0.0) {  // reachable within the knots' trust region
        in.mid_lo[i] = std::min(in.mid_lo[i], 0.8 * delta);
        in.mid_hi[i] = std::max(in.mid_hi[i], -0.8 * delta);
      }
    }
    for (int i = 0; i < n; ++i) {
      const double common = std::min(slack_l[i], slack_r[i]);
      CorridorBounds(track, ref.x[i], ref.y[i], nx[i], ny[i], res.clearance + common,
                     o.corridor_search, &in.lo[i], &in.hi[i]);
      if (in.lo[i] <= in.hi[i]) {  // side-specific extra slack (the wall distance changes ~1:1)
        in.hi[i] -= slack_l[i] - common;
        in.lo[i] += slack_r[i] - common;
        if (in.lo[i] > in.hi[i]) in.lo[i] = in.hi[i] = 0.5 * (in.lo[i] + in.hi[i]);
      }
      zero_ok = zero_ok && in.lo[i] <= 0.0 && in.hi[i] >= 0.0;
    }
    for (int i = 0; i < n && delta > 0.0; ++i) {
      if (in.lo[i] > in.hi[i]) continue;  // an empty interval stays empty (reported below)
      const double lo = std::min(std::max(in.lo[i], -delta), in.hi[i]);
      const double hi = std::max(std::min(in.hi[i], delta), lo);
      in.lo[i] = lo;
      in.hi[i] = hi;
    }
    return zero_ok;
  };
  auto solve = [&](const SparseQpSettings& qs, int k) {
    const int n = static_cast<int>(ref.x.size());
    MinCurvatureQpOutput q = SolveMinCurvatureQp(in, qs);
    res.reference_points = n;
    if (q.qp.status == QpStatus::kPrimalInfeasible) {
      int worst = -1;
      double gap = 0.0;
      for (int i = 0; i < n; ++i) {
        if (in.lo[i] - in.hi[i] > gap) {
          gap = in.lo[i] - in.hi[i];
          worst = i;
        }
      }
      char buf[320];
      if (worst >= 0) {
        std::snprintf(buf, sizeof(buf),
                      ": race line QP infeasible (%s): the corridor near s = %.1f m (x %.2f, y %.2f) "
                      "is %.2f m too narrow for the car's half width + margin = %.2f m from the walls "
                      "(lower --safety-margin or widen the map)",
                      q.qp.message.c_str(), worst * ref.step, ref.x[worst], ref.y[worst], 0.5 * gap,
                      res.clearance);
      } else {
        std::snprintf(buf, sizeof(buf),
                      ": race line QP infeasible (%s): no line within the corridor keeps |kappa| <= "
                      "%.3f rad/m (raise --curvature-limit)",
                      q.qp.message.c_str(), o.curvature_limit);
      }
      throw Error(where + buf);
    }
    if (q.qp.status != QpStatus::kSolved && q.qp.status != QpStatus::kSolvedInaccurate) {
      // Neither method converged nor certified: with every α interval non-empty that is, in
      // practice, a curvature limit no line near this reference can keep.
      std::string hint;
      if (o.curvature_limit < 1e6) {
        char buf[200];
        std::snprintf(buf, sizeof(buf), "; probably no line within the corridor near the current "
                      "one keeps |kappa| <= %.3f rad/m (raise --curvature-limit)", o.curvature_limit);
        hint = buf;
      }
      throw Error(where + ": race line QP failed (" + QpStatusName(q.qp.status) + ": " + q.qp.message +
                  ") at IQP iteration " + std::to_string(k) + hint);
    }
    return q;
  };
  // The new points r + damp·α n; their summed squared curvature ∫κ² ds, measured as the
  // comparison measures it (MeasureClosedLine at kMetricStep); the clearance between the knots,
  // raising the knots' slack where it is short.
  auto evaluate = [&](const MinCurvatureQpOutput& q, double damp, MinCurvatureIteration* it) {
    const int n = static_cast<int>(ref.x.size());
    px.resize(n);
    py.resize(n);
    for (int i = 0; i < n; ++i) {
      px[i] = ref.x[i] + damp * q.alpha[i] * q.nx[i];
      py[i] = ref.y[i] + damp * q.alpha[i] * q.ny[i];
    }
    double max_deficit = 0.0;
    const ClosedCubicSpline sp(px, py);
    for (int i = 0; i < n; ++i) {
      double deficit_l = 0.0, deficit_r = 0.0;
      for (double t : {0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875}) {
        double ex, ey, wx, wy;
        sp.Eval(i, t, &ex, &ey, nullptr, nullptr, nullptr, nullptr);
        const double deficit = res.clearance - ExactWallDistance(track.map(), ex, ey, &wx, &wy);
        if (deficit <= 0.0) continue;
        const bool left = (wx - ex) * q.nx[i] + (wy - ey) * q.ny[i] > 0.0;
        (left ? deficit_l : deficit_r) = std::max(left ? deficit_l : deficit_r, deficit);
      }
      if (deficit_l > 0.0) {
        slack_l[i] += deficit_l + 0.002;
        slack_l[(i + 1) % n] += deficit_l + 0.002;
      }
      if (deficit_r > 0.0) {
        slack_r[i] += deficit_r + 0.002;
        slack_r[(i + 1) % n] += deficit_r + 0.002;
      }
      max_deficit = std::max({max_deficit, deficit_l, deficit_r});
    }
    const ClosedCubicSpline::Samples fine = sp.SampleEqualArc(kMetricStep);
    double objective = 0.0;
    for (double k : fine.kappa) {
      objective += k * k * fine.step;
      it->max_abs_curvature = std::max(it->max_abs_curvature, std::fabs(k));
    }
    it->sum_curvature_sq = objective;
    objective += res.length_weight * fine.length;
    it->true_objective = objective;
    it->clearance_deficit = max_deficit;
  };
  auto record = [&](MinCurvatureIteration* it, int phase, const MinCurvatureQpOutput& q) {
    it->phase = phase;
    it->qp_iterations = q.qp.iterations;
    it->qp_method = q.qp.method;
    it->primal_residual = q.qp.primal_residual;
    it->dual_residual = q.qp.dual_residual;
    it->polished = q.qp.polished;
    it->curvature_error = q.curvature_error;
    it->objective = q.qp.objective;
    for (double a : q.alpha) it->max_abs_alpha = std::max(it->max_abs_alpha, std::fabs(a));
  };
  std::vector<double> best_x, best_y;
  double best_objective = kInf;
  auto consider_best = [&](const MinCurvatureIteration& it) {
    if (it.clearance_deficit <= kClearTol && it.curvature_error <= o.curvature_error_allowed &&
        it.max_abs_curvature <= o.curvature_limit + o.curvature_error_allowed &&
        it.true_objective < best_objective) {
      best_objective = it.true_objective;
      best_x = px;
      best_y = py;
    }
  };

  // Phase 1 (optional): TUM's IQP (frozen tangents, Σ κ² over the knots, the first iters_min
  // steps damped by k / iters_min) until its curvature error is below the tolerance.
  for (int k = 1; o.tum_phase && k <= o.iters_max; ++k) {
    remap_slack(static_cast<int>(ref.x.size()));
    set_bounds(0.0);
    in.frozen_tangent = true;
    in.arc_length_weighted = false;
    const MinCurvatureQpOutput q = solve(o.qp, k);
    MinCurvatureIteration it;
    record(&it, 1, q);
    const double damp = k < o.iters_min ? static_cast<double>(k) / o.iters_min : 1.0;
    evaluate(q, damp, &it);
    it.accepted = true;
    res.iterations.push_back(it);
    ref = ClosedCubicSpline(px, py).SampleEqualArc(o.step);
    if (k >= o.iters_min && it.curvature_error <= o.curvature_error_allowed &&
        it.clearance_deficit <= kClearTol) {
      break;
    }
  }
  if (o.tum_phase) {  // phase 1's slack belongs to its lines, not to phase 2's
    slack_l.assign(ref.x.size(), kKnotSlack);
    slack_r.assign(ref.x.size(), kKnotSlack);
  }

  // Phase 2: Gauss-Newton on ∫κ² ds with the exact first-order linearisation of the curvature,
  // globalised by a trust region |α| <= delta: a step is taken only when it lowers the measured
  // ∫κ² ds (or when the reference itself is outside the corridor or too close to a wall
  // between its knots, which the step repairs); delta grows after good long steps and shrinks
  // after rejected ones. Converged when a step within the trust region is accurate (curvature
  // error below the tolerance), keeps the clearance and no longer improves the line by more
  // than a relative 1e-4, or when the trust region has shrunk below 5 mm.
  double delta = o.trust_region;
  double ref_objective = kInf;
  bool ref_clear = false;
  in.frozen_tangent = false;
  in.arc_length_weighted = true;
  in.length_weight = res.length_weight;  // the QP's objective is (∫κ² ds + w L) / h
  for (int k = 1; k <= o.iters_exact; ++k) {
    const int n = static_cast<int>(ref.x.size());
    remap_slack(n);
    const bool zero_ok = set_bounds(delta);
    const MinCurvatureQpOutput q = solve(o.qp, k);
    MinCurvatureIteration it;
    record(&it, 2, q);
    evaluate(q, 1.0, &it);
    const bool clear = it.clearance_deficit <= kClearTol;
    const bool accurate = q.curvature_error <= o.curvature_error_allowed;
    const double actual = ref_objective - it.true_objective;
    const double predicted = ref.step * (q.model_objective_at_zero - q.qp.objective);
    const bool must_move = !zero_ok || !ref_clear || !std::isfinite(ref_objective);
    it.accepted = must_move || actual > 0.0;
    it.trust_region = delta;
    res.iterations.push_back(it);
    consider_best(it);
    const bool limited = it.max_abs_alpha > delta - 1e-6;
    if (!it.accepted) {
      delta *= 0.25;
      if (delta < 0.005) {
        res.converged = !best_x.empty();
        break;
      }
      continue;
    }
    const double ratio = predicted > 0.0 ? actual / predicted : 0.0;
    if (!must_move && ratio < 0.25) delta *= 0.5;
    else if (limited && (must_move || ratio > 0.75)) delta = std::min(2.0 * delta, o.trust_region_max);
    const bool small = std::isfinite(actual) && actual < 1e-4 * it.true_objective;
    ref_objective = it.true_objective;
    ref_clear = clear;
    ref = ClosedCubicSpline(px, py).SampleEqualArc(o.step);  // the next reference
    if (accurate && clear && !limited && (small || it.max_abs_alpha < 0.005)) {
      res.converged = true;
      break;
    }
  }
  if (!best_x.empty()) {
    px = best_x;
    py = best_y;
  } else if (!res.iterations.empty() &&
             res.iterations.back().max_abs_curvature > o.curvature_limit + o.curvature_error_allowed) {
    double least = kInf;
    for (const MinCurvatureIteration& it : res.iterations) least = std::min(least, it.max_abs_curvature);
    char buf[240];
    std::snprintf(buf, sizeof(buf), ": race line infeasible: no line within the corridor found keeps "
                  "|kappa| <= %.3f rad/m (the least max |kappa| of a step was %.3f; raise "
                  "--curvature-limit)", o.curvature_limit, least);
    throw Error(where + buf);
  }
  // Output: the final path's spline sampled at output_step, speeds from the profile.
  const ClosedCubicSpline::Samples fin = ClosedCubicSpline(px, py).SampleEqualArc(o.output_step);
  const int m = static_cast<int>(fin.x.size());
  RaceLine& rl = res.line;
  rl.line = ClosedPolyline(fin.x, fin.y, "optimized race line");
  rl.s = rl.line.s();
  rl.psi = fin.psi;
  rl.kappa = fin.kappa;
  std::vector<double> ds(m);
  for (int i = 0; i < m; ++i) ds[i] = (i + 1 < m ? rl.s[i + 1] : rl.line.length()) - rl.s[i];
  rl.vx = ProfileSpeeds(rl.kappa, ds, params, profile);
  rl.ax.resize(m);
  for (int i = 0; i < m; ++i) {
    const int j = (i + 1) % m;
    rl.ax[i] = (rl.vx[j] * rl.vx[j] - rl.vx[i] * rl.vx[i]) / (2.0 * ds[i]);
  }
  res.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.solve_cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  return res;
}

LineMetrics EvaluateLine(const ClosedPolyline& line, const TrackModel& track,
                         const VehicleParams& params, const VelocityProfileOptions& profile,
                         double step) {
  const ClosedCubicSpline::Samples s = MeasureClosedLine(line.x(), line.y(), step);
  LineMetrics m;
  m.length = s.length;
  const std::vector<double> ds(s.x.size(), s.step);
  const std::vector<double> v = ProfileSpeeds(s.kappa, ds, params, profile);
  m.lap_time = LapTime(ds, v);
  m.min_wall_clearance = kInf;
  m.min_speed = kInf;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    m.sum_curvature_sq += s.kappa[i] * s.kappa[i] * s.step;
    m.max_abs_curvature = std::max(m.max_abs_curvature, std::fabs(s.kappa[i]));
    m.min_wall_clearance = std::min(m.min_wall_clearance, ExactWallDistance(track.map(), s.x[i], s.y[i]));
    m.max_speed = std::max(m.max_speed, v[i]);
    m.min_speed = std::min(m.min_speed, v[i]);
  }
  return m;
}

void WriteRaceLineCsv(const RaceLine& rl, const std::filesystem::path& path,
                      const std::string& comment) {
  std::string text = "# " + comment + "\n# gtos minimum-curvature race line\n" +
                     "# s_m; x_m; y_m; psi_rad; kappa_radpm; vx_mps; ax_mps2\n";
  const int n = rl.line.size();
  char buf[256];
  for (int k = 0; k <= n; ++k) {
    const int i = k % n;
    const double s = k == n ? rl.line.length() : rl.s[i];
    std::snprintf(buf, sizeof(buf), "%.7f;%.7f;%.7f;%.7f;%.7f;%.7f;%.7f\n", s, rl.line.x()[i],
                  rl.line.y()[i], WrapTo2Pi(rl.psi[i]), rl.kappa[i], rl.vx[i], rl.ax[i]);
    text += buf;
  }
  // Temp + fsync + rename: never a half-written line; a full disk is named as such.
  io::WriteFileAtomic(path, text);
}

}  // namespace gtos
