#include "common/raceline/velocity_profile.h"

#include <algorithm>
#include <cmath>

#include "common/core/angles.h"
#include "common/core/error.h"

namespace gtos {

std::vector<double> PolylineCurvature(const ClosedPolyline& line, int k) {
  const int n = line.size();
  const auto& x = line.x();
  const auto& y = line.y();
  std::vector<double> kappa(n);
  for (int i = 0; i < n; ++i) {
    const int a = ((i - k) % n + n) % n, b = (i + k) % n;
    const double ax = x[a] - x[i], ay = y[a] - y[i];
    const double bx = x[b] - x[i], by = y[b] - y[i];
    const double cross = ax * by - ay * bx;  // < 0 for a left turn (a behind, b ahead)
    const double la = std::hypot(ax, ay), lb = std::hypot(bx, by);
    const double lab = std::hypot(bx - ax, by - ay);
    kappa[i] = -2.0 * cross / (la * lb * lab);
  }
  return kappa;
}

std::vector<double> ProfileSpeeds(const std::vector<double>& kappa, const std::vector<double>& ds,
                                  const VehicleParams& p, const VelocityProfileOptions& o) {
  const int n = static_cast<int>(kappa.size());
  GTOS_CHECK(static_cast<int>(ds.size()) == n && n >= 3, "profile sizes");
  if (!(o.v_cap > 0.0)) throw Error("velocity profile: 'v_cap' must be > 0");
  if (!(o.friction_scale > 0.0 && o.friction_scale <= 1.0)) {
    throw Error("velocity profile: 'friction_scale' must be in (0, 1]");
  }
  const double a_tot = o.friction_scale * p.mu * p.g;
  std::vector<double> vmax(n), v(n);
  for (int i = 0; i < n; ++i) {
    const double kk = std::fabs(kappa[i]);
    vmax[i] = kk > 1e-9 ? std::min(o.v_cap, std::sqrt(a_tot / kk)) : o.v_cap;
    v[i] = vmax[i];
  }
  auto avail = [&](double vi, double kk, bool accel) {
    const double alat = vi * vi * kk;
    const double rem = a_tot * a_tot - alat * alat;
    double a = rem > 0.0 ? std::sqrt(rem) : 0.0;
    double lim = p.a_max;
    if (accel && vi > p.v_switch) lim = p.a_max * p.v_switch / vi;
    return std::min(a, lim);
  };
  // Iterate both passes around the loop until nothing changes.
  for (int sweep = 0; sweep < 4; ++sweep) {
    for (int k = 0; k < 2 * n; ++k) {
      const int i = k % n, j = (i + 1) % n;
      const double a = avail(v[i], std::fabs(kappa[i]), true);
      v[j] = std::min(v[j], std::sqrt(v[i] * v[i] + 2.0 * a * ds[i]));
    }
    for (int k = 2 * n; k > 0; --k) {
      const int j = k % n, i = (j - 1 + n) % n;
      const double a = avail(v[j], std::fabs(kappa[j]), false);
      v[i] = std::min(v[i], std::sqrt(v[j] * v[j] + 2.0 * a * ds[i]));
    }
  }
  return v;
}

double LapTime(const std::vector<double>& ds, const std::vector<double>& v) {
  const int n = static_cast<int>(v.size());
  double t = 0.0;
  for (int i = 0; i < n; ++i) {
    const double vm = 0.5 * (v[i] + v[(i + 1) % n]);
    t += ds[i] / std::max(vm, 1e-6);
  }
  return t;
}

double ProfileLapTime(const RaceLine& line) { return LapTime(line.line.segment_lengths(), line.vx); }

RaceLine RaceLineFromPath(const ClosedPolyline& path, const VehicleParams& params,
                          const VelocityProfileOptions& options) {
  RaceLine rl;
  rl.line = path;
  const int n = path.size();
  const std::vector<double>& ds = path.segment_lengths();
  rl.kappa = PolylineCurvature(path);
  rl.vx = ProfileSpeeds(rl.kappa, ds, params, options);
  rl.s = path.s();
  rl.psi.resize(n);
  rl.ax.resize(n);
  for (int i = 0; i < n; ++i) {
    rl.psi[i] = WrapTo2Pi(path.HeadingAt(path.s()[i]));
    const int j = (i + 1) % n;
    rl.ax[i] = (rl.vx[j] * rl.vx[j] - rl.vx[i] * rl.vx[i]) / (2.0 * ds[i]);
  }
  return rl;
}

}  // namespace gtos
