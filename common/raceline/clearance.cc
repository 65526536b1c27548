#include "common/raceline/clearance.h"

#include <algorithm>
#include <cmath>

#include "common/core/angles.h"
#include "common/raceline/velocity_profile.h"

namespace gtos {

void NormalWallDistances(const OccupancyMap& map, double x, double y, double nx, double ny,
                         double cap, double* left, double* right) {
  const double step = 0.25 * map.resolution();
  for (int side = 0; side < 2; ++side) {
    const double sg = side == 0 ? 1.0 : -1.0;
    double r = 0.0;
    while (r < cap && !map.OccupiedAt(x + sg * r * nx, y + sg * r * ny)) r += step;
    (side == 0 ? *left : *right) = std::min(r, cap);
  }
}

RaceLine EnforceClearance(const RaceLine& in, const TrackModel& track, double clearance,
                          ClearanceReport* report) {
  const ClosedPolyline& path = in.line;
  const int n = path.size();
  const auto& x = path.x();
  const auto& y = path.y();
  std::vector<double> nx(n), ny(n), lo(n), hi(n), shift(n, 0.0);
  double min_before = 1e9;
  for (int i = 0; i < n; ++i) {
    const int a = (i + n - 1) % n, b = (i + 1) % n;
    const double tx = x[b] - x[a], ty = y[b] - y[a];
    const double l = std::hypot(tx, ty);
    nx[i] = -ty / l;
    ny[i] = tx / l;
    double dl, dr;
    NormalWallDistances(track.map(), x[i], y[i], nx[i], ny[i], 5.0, &dl, &dr);
    min_before = std::min({min_before, dl, dr});
    lo[i] = clearance - dr;  // a shift to the left of at least this keeps the right wall away
    hi[i] = dl - clearance;  // ... and at most this keeps the left wall away
    if (lo[i] > hi[i]) lo[i] = hi[i] = 0.5 * (lo[i] + hi[i]);
    shift[i] = std::clamp(0.0, lo[i], hi[i]);
  }
  // Smooth the shifts (moving average over about +-1 m), re-imposing the bounds each pass.
  const double spacing = path.length() / n;
  const int k = std::max(1, static_cast<int>(std::lround(1.0 / spacing)));
  std::vector<double> tmp(n);
  for (int pass = 0; pass < 6; ++pass) {
    for (int i = 0; i < n; ++i) {
      double acc = 0.0;
      for (int j = -k; j <= k; ++j) acc += shift[((i + j) % n + n) % n];
      tmp[i] = std::clamp(acc / (2 * k + 1), lo[i], hi[i]);
    }
    shift.swap(tmp);
  }
  std::vector<double> ox(n), oy(n);
  ClearanceReport rep;
  rep.min_clearance_before = min_before;
  for (int i = 0; i < n; ++i) {
    ox[i] = x[i] + shift[i] * nx[i];
    oy[i] = y[i] + shift[i] * ny[i];
    if (std::fabs(shift[i]) > 1e-6) ++rep.points_moved;
    rep.max_shift = std::max(rep.max_shift, std::fabs(shift[i]));
  }
  RaceLine out;
  out.path = in.path;
  out.line = ClosedPolyline(ox, oy, "race line with clearance");
  out.s = out.line.s();
  out.kappa = PolylineCurvature(out.line);
  out.vx = in.vx;
  out.ax = in.ax;
  out.psi.resize(n);
  double min_after = 1e9;
  for (int i = 0; i < n; ++i) {
    out.psi[i] = WrapTo2Pi(out.line.HeadingAt(out.s[i]));
    double dl, dr;
    NormalWallDistances(track.map(), ox[i], oy[i], nx[i], ny[i], 5.0, &dl, &dr);
    min_after = std::min({min_after, dl, dr});
  }
  rep.min_clearance_after = min_after;
  if (report) *report = rep;
  return out;
}

}  // namespace gtos
