#include "common/raceline/min_curvature.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "common/core/angles.h"
#include "common/core/error.h"
#include "common/raceline/closed_spline.h"

namespace gtos {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Extra clearance demanded at the knots, so that the spline between knots (0.4 m apart, bending
// at most ~1/m) keeps the margin: the chord sag is h²κ/8 ≈ 0.02 m at worst, mostly much less.
constexpr double kKnotSlack = 0.015;
// An iterate counts as keeping the clearance when no point between its knots is closer to a wall
// than the clearance by more than this (the map's pixels make the wall distance itself jump).
constexpr double kClearTol = 0.003;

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
  if (patience < 1) bad("patience", "must be >= 1");
  if (iters_exact < 1) bad("iters_exact", "must be >= 1");
  if (iters_min < 1 || iters_max < iters_min) bad("iters_min/iters_max", "need 1 <= iters_min <= iters_max");
  if (!(curvature_error_allowed > 0.0)) bad("curvature_error_allowed", "must be > 0 rad/m");
  if (!(corridor_search > 0.0)) bad("corridor_search", "must be > 0 m");
  if (!(trust_region > 0.0)) bad("trust_region", "must be > 0 m");
  if (!(output_step >= 0.01 && output_step <= 2.0)) bad("output_step", "must be in [0.01, 2] m");
}

MinCurvatureQpOutput SolveMinCurvatureQp(const MinCurvatureQpInput& in,
                                         const SparseQpSettings& settings) {
  const int n = static_cast<int>(in.x.size());
  if (n < 4 || in.y.size() != in.x.size() || in.lo.size() != in.x.size() ||
      in.hi.size() != in.x.size()) {
    throw Error("min-curvature QP: needs >= 4 reference points with x, y, lo, hi of equal size");
  }
  const ClosedCubicSpline ref(in.x, in.y);
  MinCurvatureQpOutput out;
  LeftNormals(ref, &out.nx, &out.ny);
  double len = 0.0;
  for (int i = 0; i < n; ++i) len += std::hypot(in.x[(i + 1) % n] - in.x[i], in.y[(i + 1) % n] - in.y[i]);
  const double h = len / n;  // variable scaling only: D̂ = D / h, M̂ = M / h²
  // Unknown blocks.
  const int kA = 0, kDx = n, kDy = 2 * n, kMx = 3 * n, kMy = 4 * n, kK = 5 * n, nv = 6 * n;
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
  // Linearised curvature: κ_i − ∇κ·(D̂, M̂)_i = κ0_i − ∇κ·(D̂0, M̂0)_i, then |κ_i| <= limit.
  for (int i = 0; i < n; ++i) {
    const double a = ref.dx()[i] / h, b = ref.dy()[i] / h;
    const double c = ref.ddx()[i] / (h * h), d = ref.ddy()[i] / (h * h);
    const double s = a * a + b * b, den = s * std::sqrt(s), num = a * d - b * c;
    const double k0 = num / den;
    const double ga = in.frozen_tangent ? 0.0 : d / den - 3.0 * a * num / (den * s);
    const double gb = in.frozen_tangent ? 0.0 : -c / den - 3.0 * b * num / (den * s);
    const double gc = -b / den, gd = a / den;
    const double rhs = k0 - (ga * a + gb * b + gc * c + gd * d);
    const int q = add_row(rhs, rhs);
    t.emplace_back(q, kK + i, 1.0);
    t.emplace_back(q, kDx + i, -ga);
    t.emplace_back(q, kDy + i, -gb);
    t.emplace_back(q, kMx + i, -gc);
    t.emplace_back(q, kMy + i, -gd);
  }
  for (int i = 0; i < n; ++i) t.emplace_back(add_row(-in.curvature_limit, in.curvature_limit), kK + i, 1.0);

  SparseQp& qp = out.problem;
  qp.A.resize(row, nv);
  qp.A.setFromTriplets(t.begin(), t.end());
  qp.l = Eigen::Map<const Eigen::VectorXd>(l.data(), row);
  qp.u = Eigen::Map<const Eigen::VectorXd>(u.data(), row);
  qp.q = Eigen::VectorXd::Zero(nv);
  std::vector<Eigen::Triplet<double>> pt;
  for (int i = 0; i < n; ++i) pt.emplace_back(kK + i, kK + i, 2.0);  // ½ xᵀPx = Σ κ²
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
    out.kappa_lin[i] = out.qp.x[kK + i];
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
  MinCurvatureResult res;
  res.clearance = 0.5 * params.width + o.safety_margin;
  ClosedCubicSpline::Samples ref =
      ClosedCubicSpline(track.centerline().line.x(), track.centerline().line.y()).SampleEqualArc(o.step);
  std::vector<double> px, py;
  MinCurvatureQpInput in;
  in.curvature_limit = o.curvature_limit;
  // Extra clearance per knot: kKnotSlack, raised where the spline between two knots came closer
  // to a wall than the clearance (the QP constrains the knots only).
  std::vector<double> slack_l(ref.x.size(), kKnotSlack), slack_r(ref.x.size(), kKnotSlack), slack_tmp;
  std::vector<double> best_x, best_y;
  double best_objective = kInf;
  int since_best = 0;
  double last_error = kInf;
  for (int phase = o.tum_phase ? 1 : 2; phase <= 2; ++phase) {
  in.frozen_tangent = phase == 1;
  if (phase == 2) {  // phase 1's slack belongs to its lines, not to the exact IQP's
    slack_l.assign(ref.x.size(), kKnotSlack);
    slack_r.assign(ref.x.size(), kKnotSlack);
  }
  const int iters_this_phase = phase == 1 ? o.iters_max : o.iters_exact;
  for (int k = 1; k <= iters_this_phase; ++k) {
    const int n = static_cast<int>(ref.x.size());
    for (std::vector<double>* sl : {&slack_l, &slack_r}) {
      if (static_cast<int>(sl->size()) == n) continue;  // re-sampling changed the count: map by index
      slack_tmp.resize(n);
      for (int i = 0; i < n; ++i) {
        slack_tmp[i] = (*sl)[std::min(sl->size() - 1, static_cast<std::size_t>(
            static_cast<double>(i) * static_cast<double>(sl->size()) / n))];
      }
      sl->swap(slack_tmp);
    }
    in.x = ref.x;
    in.y = ref.y;
    in.lo.resize(n);
    in.hi.resize(n);
    {
      const ClosedCubicSpline sp(ref.x, ref.y);
      std::vector<double> nx, ny;
      LeftNormals(sp, &nx, &ny);
      for (int i = 0; i < n; ++i) {
        const double common = std::min(slack_l[i], slack_r[i]);
        CorridorBounds(track, ref.x[i], ref.y[i], nx[i], ny[i], res.clearance + common,
                       o.corridor_search, &in.lo[i], &in.hi[i]);
        if (in.lo[i] <= in.hi[i]) {  // side-specific extra slack (the wall distance changes ~1:1)
          in.hi[i] -= slack_l[i] - common;
          in.lo[i] += slack_r[i] - common;
          if (in.lo[i] > in.hi[i]) in.lo[i] = in.hi[i] = 0.5 * (in.lo[i] + in.hi[i]);
        }
      }
      // Trust region, kept inside the corridor interval (and an empty interval stays empty).
      for (int i = 0; i < n && phase == 2; ++i) {
        if (in.lo[i] > in.hi[i]) continue;
        const double lo = std::min(std::max(in.lo[i], -o.trust_region), in.hi[i]);
        const double hi = std::max(std::min(in.hi[i], o.trust_region), lo);
        in.lo[i] = lo;
        in.hi[i] = hi;
      }
    }
    // While the linearisation is poor (the last step's curvature error far above the
    // tolerance) a rough QP solution will do: no polishing, few ADMM iterations.
    SparseQpSettings qs = o.qp;
    if (last_error > 10.0 * o.curvature_error_allowed) {
      qs.polish = false;
      qs.max_iter = std::min(qs.max_iter, 400);
      qs.eps_abs = std::max(qs.eps_abs, 1e-4);
      qs.eps_rel = std::max(qs.eps_rel, 1e-4);
    }
    const MinCurvatureQpOutput q = SolveMinCurvatureQp(in, qs);
    last_error = q.curvature_error;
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
    if (q.qp.status != QpStatus::kSolved && q.qp.status != QpStatus::kSolvedInaccurate && qs.polish) {
      throw Error(where + ": race line QP failed (" + QpStatusName(q.qp.status) + " " + q.qp.message +
                  ") at IQP iteration " + std::to_string(k));
    }
    MinCurvatureIteration it;
    it.phase = phase;
    it.qp_iterations = q.qp.iterations;
    it.primal_residual = q.qp.primal_residual;
    it.dual_residual = q.qp.dual_residual;
    it.polished = q.qp.polished;
    it.curvature_error = q.curvature_error;
    it.objective = q.qp.objective;
    for (double a : q.alpha) it.max_abs_alpha = std::max(it.max_abs_alpha, std::fabs(a));
    res.iterations.push_back(it);
    const double damp = phase == 1 && k < o.iters_min ? static_cast<double>(k) / o.iters_min : 1.0;
    px.resize(n);
    py.resize(n);
    for (int i = 0; i < n; ++i) {
      px[i] = ref.x[i] + damp * q.alpha[i] * q.nx[i];
      py[i] = ref.y[i] + damp * q.alpha[i] * q.ny[i];
    }
    const bool limited = phase == 2 && it.max_abs_alpha > o.trust_region - 1e-6;
    const int k_min = phase == 1 ? o.iters_min : 1;
    // Clearance between the knots (the QP constrains the knots only) and the true objective
    // ∫κ² ds of this iterate; the best clear, accurate iterate is the result.
    double max_deficit = 0.0;
    const ClosedCubicSpline sp(px, py);
    const std::vector<double> seg = sp.SegmentLengths();
    double objective = 0.0;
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
      const double kk = sp.KnotCurvature(i);
      objective += kk * kk * 0.5 * (seg[i] + seg[(i + n - 1) % n]);
    }
    res.iterations.back().true_objective = objective;
    res.iterations.back().clearance_deficit = max_deficit;
    const bool clear = max_deficit <= kClearTol;
    const bool accurate = k >= k_min && q.curvature_error <= o.curvature_error_allowed;
    if (accurate && clear && objective < best_objective) {
      best_objective = objective;
      best_x = px;
      best_y = py;
      since_best = 0;
    } else if (phase == 2 && accurate && clear) {
      ++since_best;  // a valid line, but no better: count towards patience
    }
    const bool done = accurate && !limited && clear;
    ref = ClosedCubicSpline(px, py).SampleEqualArc(o.step);  // the next reference
    if (done) {
      res.converged = phase == 2;
      break;
    }
    if (phase == 2 && since_best >= o.patience && !best_x.empty()) {
      res.converged = true;  // the exact IQP moves on but no longer improves the best line
      break;
    }
  }
  }
  if (!best_x.empty()) {
    px = best_x;
    py = best_y;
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
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f) throw Error(path.string() + ": cannot write the race line (check the folder exists)");
    f << "# " << comment << "\n# gtos minimum-curvature race line\n"
      << "# s_m; x_m; y_m; psi_rad; kappa_radpm; vx_mps; ax_mps2\n";
    const int n = rl.line.size();
    char buf[256];
    for (int k = 0; k <= n; ++k) {
      const int i = k % n;
      const double s = k == n ? rl.line.length() : rl.s[i];
      std::snprintf(buf, sizeof(buf), "%.7f;%.7f;%.7f;%.7f;%.7f;%.7f;%.7f\n", s, rl.line.x()[i],
                    rl.line.y()[i], WrapTo2Pi(rl.psi[i]), rl.kappa[i], rl.vx[i], rl.ax[i]);
      f << buf;
    }
    if (!f) throw Error(path.string() + ": writing the race line failed (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw Error(path.string() + ": cannot write the race line: " + ec.message());
}

}  // namespace gtos
