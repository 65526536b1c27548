#include "common/planner/frenet_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "common/control/pure_pursuit.h"
#include "common/control/solo_laps.h"
#include "common/core/angles.h"
#include "common/core/error.h"
#include "common/sim/collision.h"

namespace gtos {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kSpeedSamples = 10;  // samples of the speed-tracking cost over the horizon

}  // namespace

// ---- Polynomials ------------------------------------------------------------------------------

double QuinticPolynomial::X(double t) const {
  return c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
}
double QuinticPolynomial::V(double t) const {
  return c[1] + t * (2.0 * c[2] + t * (3.0 * c[3] + t * (4.0 * c[4] + t * 5.0 * c[5])));
}
double QuinticPolynomial::A(double t) const {
  return 2.0 * c[2] + t * (6.0 * c[3] + t * (12.0 * c[4] + t * 20.0 * c[5]));
}
double QuinticPolynomial::Jerk(double t) const { return 6.0 * c[3] + t * (24.0 * c[4] + t * 60.0 * c[5]); }

QuinticPolynomial QuinticFromBoundary(double x0, double v0, double a0, double x1, double v1, double a1, double T) {
  GTOS_CHECK(T > 0.0, "quintic: T must be > 0");
  QuinticPolynomial p;
  p.c[0] = x0;
  p.c[1] = v0;
  p.c[2] = 0.5 * a0;
  // What the first three terms leave at T, then the 3x3 system in closed form.
  const double dx = x1 - (x0 + v0 * T + 0.5 * a0 * T * T);
  const double dv = v1 - (v0 + a0 * T);
  const double da = a1 - a0;
  const double T2 = T * T, T3 = T2 * T;
  p.c[3] = (10.0 * dx - 4.0 * dv * T + 0.5 * da * T2) / T3;
  p.c[4] = (-15.0 * dx + 7.0 * dv * T - da * T2) / (T3 * T);
  p.c[5] = (6.0 * dx - 3.0 * dv * T + 0.5 * da * T2) / (T3 * T2);
  return p;
}

double QuarticPolynomial::X(double t) const { return c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * c[4]))); }
double QuarticPolynomial::V(double t) const { return c[1] + t * (2.0 * c[2] + t * (3.0 * c[3] + t * 4.0 * c[4])); }
double QuarticPolynomial::A(double t) const { return 2.0 * c[2] + t * (6.0 * c[3] + t * 12.0 * c[4]); }
double QuarticPolynomial::Jerk(double t) const { return 6.0 * c[3] + t * 24.0 * c[4]; }

QuarticPolynomial QuarticFromBoundary(double x0, double v0, double a0, double v1, double a1, double T) {
  GTOS_CHECK(T > 0.0, "quartic: T must be > 0");
  QuarticPolynomial p;
  p.c[0] = x0;
  p.c[1] = v0;
  p.c[2] = 0.5 * a0;
  const double dv = v1 - (v0 + a0 * T);
  const double da = a1 - a0;
  p.c[3] = (3.0 * dv - da * T) / (3.0 * T * T);
  p.c[4] = (da * T - 2.0 * dv) / (4.0 * T * T * T);
  return p;
}

double SquaredJerkIntegral(const QuinticPolynomial& p, double T) {
  // jerk = a + b t + c t^2
  const double a = 6.0 * p.c[3], b = 24.0 * p.c[4], c = 60.0 * p.c[5];
  const double T2 = T * T, T3 = T2 * T;
  return a * a * T + a * b * T2 + (b * b + 2.0 * a * c) * T3 / 3.0 + b * c * T3 * T / 2.0 + c * c * T3 * T2 / 5.0;
}

double SquaredJerkIntegral(const QuarticPolynomial& p, double T) {
  const double a = 6.0 * p.c[3], b = 24.0 * p.c[4];
  return a * a * T + a * b * T * T + b * b * T * T * T / 3.0;
}

// ---- Frenet frame -----------------------------------------------------------------------------

FrenetFrame::FrenetFrame(const ClosedPolyline& line) : line_(line) {
  const int n = line_.size();
  const auto& x = line_.x();
  const auto& y = line_.y();
  const auto& seg = line_.segment_lengths();
  theta_.resize(n);
  kappa_.resize(n);
  for (int i = 0; i < n; ++i) {
    const int a = (i - 1 + n) % n, b = (i + 1) % n;
    theta_[i] = std::atan2(y[b] - y[a], x[b] - x[a]);
  }
  // Curvature: heading change over a window of +-0.5 m (at least one vertex each way, at most a
  // quarter of the loop).
  const double half_window = 0.5;
  const int max_k = std::max(1, n / 4);
  for (int i = 0; i < n; ++i) {
    int f = i, b = i;
    double lf = 0.0, lb = 0.0;
    for (int k = 0; k < max_k && (k == 0 || lf < half_window); ++k) {
      lf += seg[f];
      f = (f + 1) % n;
    }
    for (int k = 0; k < max_k && (k == 0 || lb < half_window); ++k) {
      b = (b - 1 + n) % n;
      lb += seg[b];
    }
    kappa_[i] = WrapToPi(theta_[f] - theta_[b]) / (lf + lb);
  }
}

int FrenetFrame::Locate(double s, int* hint) const {
  const auto& S = line_.s();
  const int n = line_.size();
  const double len = line_.length();
  int i = hint != nullptr ? *hint : -1;
  if (i >= 0 && i < n) {
    for (int k = 0; k < 64; ++k) {
      const double lo = S[i], hi = i + 1 < n ? S[i + 1] : len;
      if (s < lo) {
        if (i == 0) break;
        --i;
      } else if (s >= hi) {
        if (i == n - 1) break;
        ++i;
      } else {
        *hint = i;
        return i;
      }
    }
  }
  i = line_.SegmentAt(s);
  if (hint != nullptr) *hint = i;
  return i;
}

FrenetFrame::Point FrenetFrame::At(double s, int* hint) const {
  const double ws = line_.Wrap(s);
  const int i = Locate(ws, hint);
  const int n = line_.size();
  const int j = (i + 1) % n;
  const double len = line_.segment_lengths()[i];
  const double u = ws - line_.s()[i];
  const double ex = (line_.x()[j] - line_.x()[i]) / len, ey = (line_.y()[j] - line_.y()[i]) / len;
  Point p;
  p.x = line_.x()[i] + ex * u;
  p.y = line_.y()[i] + ey * u;
  p.theta = theta_[i] + WrapToPi(theta_[j] - theta_[i]) * (u / len);
  p.dkappa = (kappa_[j] - kappa_[i]) / len;
  p.kappa = kappa_[i] + p.dkappa * u;
  return p;
}

void FrenetFrame::ToCartesian(double s, double d, double* x, double* y, int* hint) const {
  const Point r = At(s, hint);
  *x = r.x - std::sin(r.theta) * d;
  *y = r.y + std::cos(r.theta) * d;
}

CartesianState FrenetFrame::ToCartesian(const FrenetState& f, int* hint) const {
  // p = r(s) + d n(s); with dt/ds = kappa n and dn/ds = -kappa t:
  //   p'  = A t + B n,                      A = s' (1 - kappa d), B = d'
  //   p'' = (A' - kappa s' B) t + (A kappa s' + d'') n,  A' = s'' (1 - kappa d) - s' (kappa' s' d + kappa d')
  const Point r = At(f.s, hint);
  const double ct = std::cos(r.theta), st = std::sin(r.theta);
  CartesianState c;
  c.x = r.x - st * f.d;
  c.y = r.y + ct * f.d;
  const double one_m = 1.0 - r.kappa * f.d;
  const double A = f.s_d * one_m, B = f.d_d;
  const double A_d = f.s_dd * one_m - f.s_d * (r.dkappa * f.s_d * f.d + r.kappa * f.d_d);
  const double at = A_d - r.kappa * f.s_d * B;
  const double an = A * r.kappa * f.s_d + f.d_dd;
  c.v = std::hypot(A, B);
  c.theta = r.theta + std::atan2(B, A);
  if (c.v > 1e-9) {
    c.a = (A * at + B * an) / c.v;
    c.kappa = (A * an - B * at) / (c.v * c.v * c.v);
  } else {
    c.a = at;
    c.kappa = 0.0;
  }
  return c;
}

FrenetPoint FrenetFrame::Project(double x, double y, int hint) const {
  const FrenetPoint coarse = hint < 0 ? line_.Project(x, y) : line_.ProjectNear(x, y, hint);
  // Newton on g(s) = (p - r(s)) . t(s): g' = -(e_i . t) + theta' (p - r) . n, e_i the segment's
  // direction, theta' the interpolated heading's rate.
  const int n = line_.size();
  double s = coarse.s;
  int h = coarse.segment;
  double d = coarse.d;
  bool converged = false;
  for (int it = 0; it < 12; ++it) {
    const Point r = At(s, &h);
    const int j = (h + 1) % n;
    const double len = line_.segment_lengths()[h];
    const double ex = (line_.x()[j] - line_.x()[h]) / len, ey = (line_.y()[j] - line_.y()[h]) / len;
    const double ct = std::cos(r.theta), st = std::sin(r.theta);
    const double px = x - r.x, py = y - r.y;
    const double g = px * ct + py * st;
    d = -px * st + py * ct;
    const double dtheta = WrapToPi(theta_[j] - theta_[h]) / len;
    const double gp = -(ex * ct + ey * st) + dtheta * d;
    if (!(std::fabs(gp) > 1e-9)) break;
    const double step = std::clamp(-g / gp, -1.0, 1.0);
    s = line_.Wrap(s + step);
    if (std::fabs(step) < 1e-12) {
      converged = true;
      break;
    }
  }
  if (!converged) {
    // Far from the line (|d| near the radius of curvature) or a degenerate step: the polyline's
    // projection (within the frame's heading interpolation, not exact).
    return coarse;
  }
  const Point r = At(s, &h);
  FrenetPoint f;
  f.s = s;
  f.segment = h;
  f.d = -(x - r.x) * std::sin(r.theta) + (y - r.y) * std::cos(r.theta);
  return f;
}

FrenetState FrenetFrame::ToFrenet(const CartesianState& c, int hint, int* segment) const {
  const FrenetPoint p = Project(c.x, c.y, hint);
  if (segment != nullptr) *segment = p.segment;
  int h = p.segment;
  const Point r = At(p.s, &h);
  const double dth = c.theta - r.theta;
  const double cd = std::cos(dth), sd = std::sin(dth);
  FrenetState f;
  f.s = p.s;
  f.d = p.d;
  const double one_m = 1.0 - r.kappa * f.d;
  const double A = c.v * cd, B = c.v * sd;
  f.s_d = A / one_m;
  f.d_d = B;
  // p'' = a T + v^2 kappa N, in the reference's (t, n).
  const double at = c.a * cd - c.v * c.v * c.kappa * sd;
  const double an = c.a * sd + c.v * c.v * c.kappa * cd;
  f.d_dd = an - A * r.kappa * f.s_d;
  const double A_d = at + r.kappa * f.s_d * B;
  f.s_dd = (A_d + f.s_d * (r.dkappa * f.s_d * f.d + r.kappa * f.d_d)) / one_m;
  return f;
}

// ---- Planner ----------------------------------------------------------------------------------

const char* FrenetCheckName(FrenetCheck c) {
  switch (c) {
    case FrenetCheck::kOk: return "ok";
    case FrenetCheck::kSpeed: return "speed";
    case FrenetCheck::kAccel: return "acceleration";
    case FrenetCheck::kCurvature: return "curvature";
    case FrenetCheck::kWall: return "wall";
    case FrenetCheck::kCar: return "car";
    case FrenetCheck::kTracking: return "tracking";
  }
  return "?";
}

FrenetState EvaluateCandidate(const FrenetCandidate& c, double t) {
  FrenetState f;
  if (t <= c.T) {
    f.s = c.lon.X(t);
    f.s_d = c.lon.V(t);
    f.s_dd = c.lon.A(t);
  } else {
    const double v = c.lon.V(c.T);
    f.s = c.lon.X(c.T) + v * (t - c.T);
    f.s_d = v;
  }
  const double tl = c.T_lat > 0.0 ? c.T_lat : c.T;
  if (t <= tl) {
    f.d = c.lat.X(t);
    f.d_d = c.lat.V(t);
    f.d_dd = c.lat.A(t);
  } else {
    f.d = c.lat.X(tl);
  }
  return f;
}

void FrenetConfig::Validate() const {
  for (int i = 0; i < kTimes; ++i) {
    if (!(times[i] > 0.0) || (i > 0 && !(times[i] > times[i - 1]))) {
      throw Error("frenet planner: 'times' must be > 0 and increasing");
    }
  }
  for (double f : speed_fractions) {
    if (!(f >= 0.0 && f <= 1.5)) throw Error("frenet planner: 'speed_fractions' must be in [0, 1.5]");
  }
  for (double o : offsets) {
    if (!std::isfinite(o) || std::fabs(o) > 5.0) throw Error("frenet planner: 'offsets' must be within +-5 m");
  }
  if (replan_every < 1) throw Error("frenet planner: 'replan_every' must be >= 1");
  if (!(dt > 0.0)) throw Error("frenet planner: 'dt' must be > 0");
  if (!(k_jerk >= 0 && k_time >= 0 && k_offset >= 0 && k_speed >= 0 && k_lat >= 0 && k_lon >= 0)) {
    throw Error("frenet planner: cost weights must be >= 0");
  }
  if (!(speed_scale > 0.0 && speed_scale <= 1.5)) throw Error("frenet planner: 'speed_scale' must be in (0, 1.5]");
  if (!(speed_tolerance >= 0.0)) throw Error("frenet planner: 'speed_tolerance' must be >= 0");
  if (!(lateral_accel_fraction > 0.0 && total_accel_fraction > 0.0 && brake_fraction > 0.0)) {
    throw Error("frenet planner: acceleration fractions must be > 0");
  }
  if (!(wall_margin >= 0.0 && opponent_margin_long >= 0.0 && opponent_margin_lat >= 0.0 &&
        opponent_margin_growth >= 0.0 && follow_speed_drop >= 0.0 && opponent_max_lateral_speed >= 0.0)) {
    throw Error("frenet planner: margins must be >= 0");
  }
  if (verify_candidates < 0 || verify_steps < 1) throw Error("frenet planner: need verify_candidates >= 0, verify_steps >= 1");
  if (!(reuse_tolerance_d >= 0.0 && reuse_tolerance_v >= 0.0)) {
    throw Error("frenet planner: reuse tolerances must be >= 0");
  }
  if (!(lookahead_min > 0.0 && lookahead_max >= lookahead_min && lookahead_gain >= 0.0)) {
    throw Error("frenet planner: need 0 < lookahead_min <= lookahead_max, lookahead_gain >= 0");
  }
}

FrenetPlanner::FrenetPlanner(const TrackModel& track, const RaceLine& line, const VehicleParams& vehicle,
                             const FrenetConfig& config)
    : track_(&track), vehicle_(vehicle), config_(config), frame_(line.line), speed_(line.vx) {
  config_.Validate();
  vehicle_.Validate();
  GTOS_CHECK(static_cast<int>(speed_.size()) == line.line.size(), "frenet planner: one speed per line point");
  kappa_max_ = std::tan(std::min(vehicle_.s_max, -vehicle_.s_min)) / vehicle_.wheelbase();
}

double FrenetPlanner::LineSpeed(double s, int* hint) const {
  const ClosedPolyline& line = frame_.line();
  const double ws = line.Wrap(s);
  const int h = frame_.Segment(ws, hint);
  const int j = (h + 1) % line.size();
  const double u = (ws - line.s()[h]) / line.segment_lengths()[h];
  return config_.speed_scale * (speed_[h] + (speed_[j] - speed_[h]) * u);
}

FrenetCheck FrenetPlanner::Check(const FrenetCandidate& c, std::span<const OrientedBox> opponent,
                                 std::span<CartesianState> samples, double* fail_time) const {
  constexpr int K = FrenetConfig::kSteps;
  GTOS_CHECK(static_cast<int>(samples.size()) >= K + 1, "frenet check: samples buffer");
  const bool with_opp = static_cast<int>(opponent.size()) >= K + 1;
  const double h = horizon() / K;
  const double mu_g = vehicle_.mu * vehicle_.g;
  const double a_lat_max = config_.lateral_accel_fraction * mu_g;
  const double a_tot2 = std::pow(config_.total_accel_fraction * mu_g, 2);
  const double brake = config_.brake_fraction * vehicle_.a_max;
  const double grow = 2.0 * config_.wall_margin;
  const OccupancyMap& map = track_->map();
  int hint = -1;
  for (int k = 0; k <= K; ++k) {
    const double t = k * h;
    const FrenetState f = EvaluateCandidate(c, t);
    const CartesianState cs = frame_.ToCartesian(f, &hint);
    samples[k] = cs;
    if (k == 0) continue;
    FrenetCheck fail = FrenetCheck::kOk;
    if (t <= c.T + 1e-9) {
      const double a_lat = cs.v * cs.v * std::fabs(cs.kappa);
      const double a_up = cs.v > vehicle_.v_switch ? vehicle_.a_max * vehicle_.v_switch / cs.v : vehicle_.a_max;
      if (f.s_d < -1e-6 || cs.v > LineSpeed(f.s, &hint) * (1.0 + config_.speed_tolerance)) {
        fail = FrenetCheck::kSpeed;
      } else if (std::fabs(cs.kappa) > kappa_max_) {
        fail = FrenetCheck::kCurvature;
      } else if (a_lat > a_lat_max || cs.a > a_up || cs.a < -brake || cs.a * cs.a + a_lat * a_lat > a_tot2) {
        fail = FrenetCheck::kAccel;
      }
    }
    if (fail == FrenetCheck::kOk) {
      const OrientedBox box{cs.x, cs.y, cs.theta, vehicle_.length, vehicle_.width};
      // The margin applies from wall_margin_after on, so that a car already close to a wall still
      // finds the paths that lead away from it.
      const double g = t >= config_.wall_margin_after ? grow : 0.0;
      if (BoxHitsMap(map, OrientedBox{cs.x, cs.y, cs.theta, box.length + g, box.width + g})) {
        fail = FrenetCheck::kWall;
      } else if (with_opp && BoxesOverlap(box, opponent[k])) {
        fail = FrenetCheck::kCar;
      }
    }
    if (fail != FrenetCheck::kOk) {
      if (fail_time != nullptr) *fail_time = t;
      return fail;
    }
  }
  if (fail_time != nullptr) *fail_time = kInf;
  return FrenetCheck::kOk;
}

void FrenetPlanner::PredictOpponent(const FrenetPrediction& p, std::span<OrientedBox> boxes, bool margins) const {
  constexpr int K = FrenetConfig::kSteps;
  GTOS_CHECK(static_cast<int>(boxes.size()) >= K + 1, "frenet prediction: boxes buffer");
  const double h = horizon() / K;
  const bool grow = margins && !p.behind;
  // Along the line the box covers both the car going on at s' and the car keeping its share of
  // the line's speed (slowing for the corners ahead as the line does, speeding up out of them):
  // these cars race the line's profile.
  int hint = -1, hint_p = -1;
  const double v_here = LineSpeed(p.s, &hint_p);
  const double ratio = v_here > 1e-6 ? std::clamp(p.s_d / v_here, 0.0, 1.5) : 1.0;
  double s_profile = p.s;
  for (int k = 0; k <= K; ++k) {
    const double t = k * h;
    if (k > 0) s_profile += h * ratio * LineSpeed(s_profile, &hint_p);
    const double s_cv = p.s + p.s_d * t;
    const double s_mid = 0.5 * (s_cv + s_profile), s_span = std::fabs(s_cv - s_profile);
    const FrenetFrame::Point r = frame_.At(s_mid, &hint);
    // Laterally the box covers both the car staying at d and the car moving on at d': lateral
    // speeds of these cars reverse within a second (bang-bang steering, returns to their line).
    const double d = p.d + 0.5 * p.d_d * t;
    const double sweep = std::fabs(p.d_d * t);
    const double ml = grow ? config_.opponent_margin_long + config_.opponent_margin_growth * t : 0.0;
    const double mw = grow ? config_.opponent_margin_lat + config_.opponent_margin_growth * t : 0.0;
    boxes[k] = OrientedBox{r.x - std::sin(r.theta) * d, r.y + std::cos(r.theta) * d, r.theta + p.dpsi,
                           vehicle_.length + s_span + 2.0 * ml, vehicle_.width + sweep + 2.0 * mw};
  }
}

FrenetState FrenetPlanner::StartState(const VehicleState& ego, FrenetMemory* mem, bool* reused) const {
  *reused = false;
  const FrenetPoint p = frame_.Project(ego[kX], ego[kY], mem->hint);
  mem->hint = p.segment;
  int h = p.segment;
  const FrenetFrame::Point r = frame_.At(p.s, &h);
  const double dth = ego[kPsi] + ego[kBeta] - r.theta;  // the centre of gravity moves along psi + beta
  const double v = ego[kV];
  FrenetState m;
  m.s = p.s;
  m.d = p.d;
  m.s_d = v * std::cos(dth) / (1.0 - r.kappa * p.d);
  m.d_d = v * std::sin(dth);
  if (mem->has_plan) {
    const double te = static_cast<double>(mem->steps - mem->plan_step) * config_.dt;
    const FrenetState q = EvaluateCandidate(FrenetCandidate{mem->lon, mem->lat, mem->T, mem->T_lat}, te);
    if (te <= horizon() && std::fabs(q.d - m.d) <= config_.reuse_tolerance_d &&
        std::fabs(q.s_d - m.s_d) <= config_.reuse_tolerance_v && std::fabs(frame_.Delta(q.s, m.s)) <= 1.0) {
      m.s_d = q.s_d;
      m.s_dd = q.s_dd;
      m.d_d = q.d_d;
      m.d_dd = q.d_dd;
      *reused = true;
    }
  }
  return m;
}

FrenetPrediction FrenetPlanner::Predict(double ego_s, const OpponentObservation& opp, FrenetMemory* mem) const {
  FrenetPrediction p;
  if (!opp.present) {
    mem->has_opp = false;
    return p;
  }
  const FrenetPoint f = frame_.Project(opp.x, opp.y, mem->opp_hint);
  int h = f.segment;
  const FrenetFrame::Point r = frame_.At(f.s, &h);
  p.present = true;
  const double ds = frame_.Delta(ego_s, f.s);
  p.s = ego_s + ds;
  p.d = f.d;
  p.dpsi = WrapToPi(opp.yaw - r.theta);
  if (mem->has_opp && mem->steps > mem->opp_step) {
    const double tp = static_cast<double>(mem->steps - mem->opp_step) * config_.dt;
    p.s_d = std::max(0.0, frame_.Delta(mem->opp_s, f.s) / tp);
    p.d_d = std::clamp((f.d - mem->opp_d) / tp, -config_.opponent_max_lateral_speed, config_.opponent_max_lateral_speed);
  }
  p.behind = ds < -vehicle_.length;
  mem->has_opp = true;
  mem->opp_hint = f.segment;
  mem->opp_s = f.s;
  mem->opp_d = f.d;
  mem->opp_step = mem->steps;
  return p;
}

void FrenetPlanner::SampleCandidate(const FrenetCandidate& c, std::span<CartesianState> samples) const {
  constexpr int K = FrenetConfig::kSteps;
  GTOS_CHECK(static_cast<int>(samples.size()) >= K + 1, "frenet sample: samples buffer");
  const double h = horizon() / K;
  int hint = -1;
  for (int k = 0; k <= K; ++k) samples[static_cast<std::size_t>(k)] = frame_.ToCartesian(EvaluateCandidate(c, k * h), &hint);
}

void FrenetPlanner::Store(const FrenetCandidate& c, std::span<const CartesianState> samples, FrenetMemory* mem) const {
  mem->has_plan = true;
  mem->plan_step = mem->steps;
  mem->lon = c.lon;
  mem->lat = c.lat;
  mem->T = c.T;
  mem->T_lat = c.T_lat;
  for (int i = 0; i < FrenetConfig::kTrackSamples; ++i) {
    const CartesianState& q = samples[static_cast<std::size_t>(i * FrenetConfig::kTrackEvery)];
    mem->px[i] = q.x;
    mem->py[i] = q.y;
    mem->pv[i] = q.v;
    mem->pa[i] = q.a;
  }
}

bool FrenetPlanner::Plan(const VehicleState& ego, const OpponentObservation& opp, FrenetMemory* mem,
                         FrenetScratch* sc, FrenetStats* stats) const {
  constexpr int NO = FrenetConfig::kOffsets, NT = FrenetConfig::kTimes, NV = FrenetConfig::kSpeeds;
  constexpr int NF = FrenetConfig::kFractions, NC = FrenetConfig::kCandidates;
  FrenetStats st;
  const FrenetState s0 = StartState(ego, mem, &st.reused_start);
  const FrenetPrediction pred = Predict(s0.s, opp, mem);
  const double H = horizon();
  // The other car matters when it can come within reach over the horizon.
  const double reach = (std::max(0.0, s0.s_d) + pred.s_d) * H + 2.0 * vehicle_.length + 2.0;
  const bool with_opp = pred.present && std::fabs(pred.s - s0.s) <= reach;
  if (with_opp) PredictOpponent(pred, sc->opp_boxes);
  const std::span<const OrientedBox> opp_boxes =
      with_opp ? std::span<const OrientedBox>(sc->opp_boxes) : std::span<const OrientedBox>();
  const bool lead = with_opp && !pred.behind && pred.s > s0.s;

  // Lateral candidates: (offset, time).
  for (int io = 0; io < NO; ++io) {
    for (int it = 0; it < NT; ++it) {
      const double T = config_.times[it], d1 = config_.offsets[io];
      const int k = io * NT + it;
      sc->lat[k] = QuinticFromBoundary(s0.d, s0.d_d, s0.d_dd, d1, 0.0, 0.0, T);
      sc->lat_cost[k] = config_.k_lat * (config_.k_jerk * SquaredJerkIntegral(sc->lat[k], T) + config_.k_time * T +
                                         config_.k_offset * d1 * d1);
    }
  }
  // Longitudinal candidates: (time, end speed). Target v_T: the line's speed where the car ends
  // the maneuver, v_T = v_line(s0 + (s0' + v_T) T / 2) (three fixed-point steps); the speed
  // checks along the way take care of slower stretches in between.
  int hint = mem->hint;
  const double v0 = std::max(0.0, s0.s_d);
  for (int it = 0; it < NT; ++it) {
    const double T = config_.times[it];
    int h2 = hint;
    double v_t = LineSpeed(s0.s + v0 * T, &h2);
    for (int k = 0; k < 3; ++k) v_t = LineSpeed(s0.s + 0.5 * (v0 + v_t) * T, &h2);
    for (int iv = 0; iv < NV; ++iv) {
      const int k = it * NV + iv;
      double v1;
      if (iv < NF) {
        v1 = config_.speed_fractions[iv] * v_t;
        sc->lon_valid[k] = true;
      } else {
        v1 = iv == NF ? pred.s_d : pred.s_d - config_.follow_speed_drop;
        sc->lon_valid[k] = lead && v1 > 0.0 && v1 < v_t;
        v1 = std::max(0.0, v1);
      }
      sc->lon[k] = QuarticFromBoundary(s0.s, s0.s_d, s0.s_dd, v1, 0.0, T);
      // Speed tracking: the mean squared difference between s' and the line's speed at s over the
      // horizon, on kSpeedSamples samples; over the tail (t > T) s' counts as min(v1, line speed).
      const QuarticPolynomial& q = sc->lon[k];
      const double xT = q.X(T), vT = q.V(T);
      double track = 0.0;
      int h3 = hint;
      for (int j = 1; j <= kSpeedSamples; ++j) {
        const double t = H * j / kSpeedSamples;
        const double sj = t <= T ? q.X(t) : xT + vT * (t - T);
        const double vl = LineSpeed(sj, &h3);
        // Beyond T the next plans follow the line's speed as far as v1 allows.
        const double e = t <= T ? q.V(t) - vl : std::min(vT, vl) - vl;
        track += e * e;
      }
      sc->lon_cost[k] = config_.k_lon * (config_.k_jerk * SquaredJerkIntegral(q, T) + config_.k_time * T +
                                         config_.k_speed * track / kSpeedSamples);
    }
  }
  int n_valid = 0;
  for (int io = 0; io < NO; ++io) {
    for (int it = 0; it < NT; ++it) {
      for (int iv = 0; iv < NV; ++iv) {
        const int idx = (io * NT + it) * NV + iv;
        const int kl = it * NV + iv;
        if (sc->lon_valid[kl]) {
          sc->cost[idx] = sc->lat_cost[io * NT + it] + sc->lon_cost[kl];
          sc->order[n_valid++] = idx;
        } else {
          sc->cost[idx] = kInf;
        }
      }
    }
  }
  std::sort(sc->order.begin(), sc->order.begin() + n_valid, [&](int a, int b) {
    return sc->cost[a] < sc->cost[b] || (sc->cost[a] == sc->cost[b] && a < b);
  });
  auto candidate = [&](int idx) {
    const int iv = idx % NV, it = (idx / NV) % NT, io = idx / (NV * NT);
    return FrenetCandidate{sc->lon[it * NV + iv], sc->lat[io * NT + it], config_.times[it], 0.0};
  };
  int chosen = -1;
  FrenetCandidate best{};
  double best_time = -1.0, best_cost = kInf;
  FrenetMemory trial;
  for (int n = 0; n < n_valid; ++n) {
    const int idx = sc->order[n];
    double fail_time = kInf;
    FrenetCheck r = Check(candidate(idx), opp_boxes, sc->samples, &fail_time);
    ++st.checked;
    if (r == FrenetCheck::kOk && st.verified < config_.verify_candidates) {
      trial = *mem;
      Store(candidate(idx), sc->samples, &trial);
      ++st.verified;
      if (!Verify(ego, trial, opp_boxes)) {
        r = FrenetCheck::kTracking;
        fail_time = horizon();  // passed the checks: preferred over every candidate that failed one
      }
    }
    if (r == FrenetCheck::kOk) {
      chosen = idx;
      break;
    }
    ++st.rejected[static_cast<std::size_t>(r)];
    if (fail_time > best_time) {
      best_time = fail_time;
      best = candidate(idx);
      best_cost = sc->cost[idx];
      sc->best_samples = sc->samples;
    }
  }
  (void)NC;
  if (chosen < 0) {
    // Nothing passed. The margins around the other car may be violated already (then every
    // candidate fails at the first sample): check again against its bare box. Two sets: the
    // emergency stops (v0 (1 - t/T)^2 from a braking of emergency_brake_fraction a_max, to each end
    // offset, the nearest first) and the candidates; the first that passes is taken, the stops
    // first unless the other car is clearly behind (then braking is what makes it hit us), else
    // the one that fails latest.
    if (with_opp) PredictOpponent(pred, sc->opp_boxes, false);
    const double a_e = config_.emergency_brake_fraction * vehicle_.a_max;
    const double v_stop = std::max(0.0, s0.s_d);
    const double Te = std::max(2.0 * v_stop / a_e, config_.times[0]);
    const QuarticPolynomial stop = QuarticFromBoundary(s0.s, v_stop, -2.0 * v_stop / Te, 0.0, 0.0, Te);
    bool found = false;
    std::array<int, NO> by_distance{};  // offsets by distance to the present one (ties: by index)
    std::iota(by_distance.begin(), by_distance.end(), 0);
    std::sort(by_distance.begin(), by_distance.end(), [&](int i, int j) {
      const double di = std::fabs(config_.offsets[i] - s0.d), dj = std::fabs(config_.offsets[j] - s0.d);
      return di < dj || (di == dj && i < j);
    });
    // The lateral part of a stop ends halfway (a car that still moves sideways when it stops
    // turns hard at the end); the first holds the present offset.
    const double Te_lat = 0.5 * Te;
    auto try_stops = [&] {
      for (int k = -1; k < NO && !found; ++k) {
        const double d1 = k < 0 ? s0.d : config_.offsets[by_distance[k]];
        const FrenetCandidate c{stop, QuinticFromBoundary(s0.d, s0.d_d, s0.d_dd, d1, 0.0, 0.0, Te_lat), Te, Te_lat};
        double fail_time = kInf;
        ++st.checked;
        const FrenetCheck rr = Check(c, opp_boxes, sc->samples, &fail_time);
        if (rr == FrenetCheck::kOk) {
          found = true;
          best = c;
          best_cost = kInf;
          sc->best_samples = sc->samples;
        } else if (fail_time > best_time) {
          best_time = fail_time;
          best = c;
          best_cost = kInf;
          sc->best_samples = sc->samples;
        }
      }
    };
    auto try_candidates = [&] {
      for (int n = 0; n < n_valid && !found && with_opp; ++n) {
        const int idx = sc->order[n];
        double fail_time = kInf;
        ++st.checked;
        if (Check(candidate(idx), opp_boxes, sc->samples, &fail_time) == FrenetCheck::kOk) {
          found = true;
          best = candidate(idx);
          best_cost = sc->cost[idx];
          sc->best_samples = sc->samples;
        } else if (fail_time > best_time) {
          best_time = fail_time;
          best = candidate(idx);
          best_cost = sc->cost[idx];
          sc->best_samples = sc->samples;
        }
      }
    };
    if (pred.present && pred.behind) {
      try_candidates();
      try_stops();
    } else {
      try_stops();
      try_candidates();
    }
    GTOS_CHECK(best.T > 0.0, "frenet planner: no candidate");
  }
  if (chosen >= 0) {
    Store(candidate(chosen), sc->samples, mem);
    st.chosen = chosen;
    st.chosen_cost = sc->cost[chosen];
  } else {
    // The checks stop at a candidate's first failing sample, so best_samples holds its samples
    // only up to there (the rest is an earlier plan's): sample it in full before storing it.
    SampleCandidate(best, sc->best_samples);
    Store(best, sc->best_samples, mem);
    st.chosen = -1;
    st.fallback = true;
    st.chosen_cost = best_cost;
  }
  if (stats != nullptr) *stats = st;
  return chosen >= 0;
}

CarCommand FrenetPlanner::Track(const VehicleState& ego, const FrenetMemory& mem) const {
  CarCommand cmd;
  if (!mem.has_plan) return cmd;
  constexpr int N = FrenetConfig::kTrackSamples;
  const VehicleParams& p = vehicle_;
  const double v = std::max(0.0, ego[kV]);
  // The pose when this command acts (after the steering delay), as PurePursuit's model form.
  const double tau = p.steer_delay_steps * config_.dt;
  const double cx = ego[kX] + v * std::cos(ego[kPsi] + ego[kBeta]) * tau;
  const double cy = ego[kY] + v * std::sin(ego[kPsi] + ego[kBeta]) * tau;
  const double psi = ego[kPsi] + ego[kPsiDot] * tau;
  // Projection onto the sampled path (nearest segment); degenerate segments (standing) skipped.
  int seg = -1;
  double best = kInf, u_best = 0.0;
  for (int i = 0; i + 1 < N; ++i) {
    const double ex = mem.px[i + 1] - mem.px[i], ey = mem.py[i + 1] - mem.py[i];
    const double l2 = ex * ex + ey * ey;
    if (!(l2 > 1e-12)) continue;
    const double u = std::clamp(((cx - mem.px[i]) * ex + (cy - mem.py[i]) * ey) / l2, 0.0, 1.0);
    const double qx = mem.px[i] + u * ex - cx, qy = mem.py[i] + u * ey - cy;
    const double d2 = qx * qx + qy * qy;
    if (d2 < best) {
      best = d2;
      seg = i;
      u_best = u;
    }
  }
  // The plan's speed and acceleration at the projection; the simulator's P law
  // (a = kp (v_cmd - v)) then gives the plan's acceleration plus kp times the speed error.
  const double tk = horizon() / FrenetConfig::kSteps * FrenetConfig::kTrackEvery;
  double vp, ap;
  if (seg < 0) {
    vp = mem.pv[0];
    ap = mem.pa[0];
  } else {
    vp = mem.pv[seg] + (mem.pv[seg + 1] - mem.pv[seg]) * u_best;
    ap = mem.pa[seg] + (mem.pa[seg + 1] - mem.pa[seg]) * u_best;
  }
  (void)tk;
  const double kp = ap >= 0.0 ? 10.0 * p.a_max / p.v_max : 10.0 * p.a_max / (-p.v_min);
  cmd.speed = std::max(0.0, vp + ap / kp);
  if (seg < 0) return cmd;  // a standing plan: wheels straight
  // The goal one lookahead along the path from the projection (beyond the end: along the last
  // segment).
  const double ld = std::clamp(config_.lookahead_min + config_.lookahead_gain * v, config_.lookahead_min,
                               config_.lookahead_max);
  const double qx = mem.px[seg] + u_best * (mem.px[seg + 1] - mem.px[seg]);
  const double qy = mem.py[seg] + u_best * (mem.py[seg + 1] - mem.py[seg]);
  double rest = ld, gx = qx, gy = qy;
  int i = seg;
  double fx = qx, fy = qy;  // walk start
  int last = seg;           // last non-degenerate segment seen
  while (true) {
    const double ex = mem.px[i + 1] - fx, ey = mem.py[i + 1] - fy;
    const double l = std::hypot(ex, ey);
    if (l >= rest && l > 1e-12) {
      gx = fx + ex * rest / l;
      gy = fy + ey * rest / l;
      rest = 0.0;
      break;
    }
    if (l > 1e-12) last = i;
    rest -= l;
    fx = mem.px[i + 1];
    fy = mem.py[i + 1];
    if (i + 2 >= N) break;
    ++i;
  }
  if (rest > 0.0) {
    const double ex = mem.px[last + 1] - mem.px[last], ey = mem.py[last + 1] - mem.py[last];
    const double l = std::hypot(ex, ey);
    gx = fx + ex * rest / l;
    gy = fy + ey * rest / l;
  }
  // The path's curvature over the lookahead: the arc tangent to the path at the projection
  // through the goal (as PurePursuit does on its line).
  const double sx = mem.px[seg + 1] - mem.px[seg], sy = mem.py[seg + 1] - mem.py[seg];
  const double sl = std::hypot(sx, sy);
  const double tx = sx / sl, ty = sy / sl;
  const double ex = gx - qx, ey = gy - qy;
  const double kappa = 2.0 * (-ty * ex + tx * ey) / std::max(ex * ex + ey * ey, 1e-6);
  cmd.steer = ModelPursuitSteer(p, ego, cx, cy, psi, gx, gy, kappa, cmd.speed);
  return cmd;
}

CarCommand FrenetPlanner::Act(const VehicleState& ego, const OpponentObservation& opp, FrenetMemory* mem,
                              FrenetScratch* scratch, FrenetStats* stats) const {
  if (mem->steps % config_.replan_every == 0) Plan(ego, opp, mem, scratch, stats);
  const CarCommand cmd = Track(ego, *mem);
  mem->delay.Push(cmd.steer, vehicle_.steer_delay_steps);
  ++mem->steps;
  return cmd;
}

bool FrenetPlanner::Verify(const VehicleState& ego, const FrenetMemory& trial, std::span<const OrientedBox> opponent) const {
  constexpr int K = FrenetConfig::kSteps;
  const bool with_opp = static_cast<int>(opponent.size()) >= K + 1;
  const double h = horizon() / K;
  VehicleState x = ego;
  SteerDelay delay = trial.delay;
  const OccupancyMap& map = track_->map();
  for (int i = 1; i <= config_.verify_steps; ++i) {
    const CarCommand cmd = Track(x, trial);
    const double steer = delay.Push(cmd.steer, vehicle_.steer_delay_steps);
    StepRk4(&x, CommandToInput(steer, cmd.speed, x, vehicle_), config_.dt, vehicle_);
    if (i % 5 == 0 || i == config_.verify_steps) {
      const OrientedBox box{x[kX], x[kY], x[kPsi], vehicle_.length, vehicle_.width};
      if (BoxHitsMap(map, box)) return false;
      if (with_opp) {
        const int k = std::min(K, static_cast<int>(std::lround(i * config_.dt / h)));
        if (BoxesOverlap(box, opponent[static_cast<std::size_t>(k)])) return false;
      }
    }
  }
  return true;
}

RaceLine FrenetLine(const TrackModel& track, const VehicleParams& vehicle) {
  return DriveLine(track, vehicle, VelocityProfileOptions{8.0, 0.8}, 0.0);
}

}  // namespace gtos
