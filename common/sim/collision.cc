#include "common/sim/collision.h"

#include <algorithm>
#include <cmath>

namespace gtos {

bool BoxesOverlap(const OrientedBox& a, const OrientedBox& b) {
  // Bounding circles first: most pairs are far apart.
  const double ra0 = 0.5 * std::hypot(a.length, a.width), rb0 = 0.5 * std::hypot(b.length, b.width);
  const double ddx = b.x - a.x, ddy = b.y - a.y;
  if (ddx * ddx + ddy * ddy > (ra0 + rb0) * (ra0 + rb0)) return false;
  const double ca = std::cos(a.yaw), sa = std::sin(a.yaw);
  const double cb = std::cos(b.yaw), sb = std::sin(b.yaw);
  const double axes[4][2] = {{ca, sa}, {-sa, ca}, {cb, sb}, {-sb, cb}};
  const double dx = b.x - a.x, dy = b.y - a.y;
  for (const auto& ax : axes) {
    // Projected half extents of each box on the axis.
    const double ra = 0.5 * a.length * std::fabs(ax[0] * ca + ax[1] * sa) +
                      0.5 * a.width * std::fabs(-ax[0] * sa + ax[1] * ca);
    const double rb = 0.5 * b.length * std::fabs(ax[0] * cb + ax[1] * sb) +
                      0.5 * b.width * std::fabs(-ax[0] * sb + ax[1] * cb);
    const double dist = std::fabs(dx * ax[0] + dy * ax[1]);
    if (dist > ra + rb) return false;
  }
  return true;
}

bool BoxHitsMap(const OccupancyMap& map, const OrientedBox& box) {
  const double half_diag = 0.5 * std::hypot(box.length, box.width);
  const std::int64_t centre = map.CellIndex(box.x, box.y);
  if (centre == map.sentinel_index() || map.Occupied(centre)) return true;
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  double gx, gy;
  map.WorldToGrid(box.x, box.y, &gx, &gy);
  const double rc = half_diag * map.inv_resolution() + 1.0;
  const bool inside_map = gx - rc >= 0 && gy - rc >= 0 && gx + rc < map.width() && gy + rc < map.height();
  // Fast path: cover the box with k circles along its long axis; when the distance transform at
  // every circle's centre exceeds its radius (plus the half cell diagonal between a point and
  // its cell centre), no obstacle cell centre can lie inside the box.
  if (inside_map) {
    const double slack = 0.7072 * map.resolution();
    const int k = std::max(1, static_cast<int>(std::ceil(box.length / std::max(box.width, 1e-9))));
    const double seg = box.length / k;
    const double r = 0.5 * std::hypot(seg, box.width) + slack;
    bool clear = true;
    for (int i = 0; i < k && clear; ++i) {
      const double off = -0.5 * box.length + (i + 0.5) * seg;
      clear = map.DistanceMetres(box.x + c * off, box.y + s * off) > r;
    }
    if (clear) return false;
  }
  // Exact test over the box's bounding rectangle in grid axes: obstacle cells (and cells off
  // the map) whose centre lies in the box. Occupancy first: most cells are free.
  const double hx = 0.5 * box.length, hy = 0.5 * box.width;
  const double rel = box.yaw - map.origin_yaw();
  const double cr = std::fabs(std::cos(rel)), sr = std::fabs(std::sin(rel));
  const double ex_c = (hx * cr + hy * sr) * map.inv_resolution() + 1.0;
  const double ey_c = (hx * sr + hy * cr) * map.inv_resolution() + 1.0;
  const int c0 = static_cast<int>(std::floor(gx - ex_c)), c1 = static_cast<int>(std::ceil(gx + ex_c));
  const int r0 = static_cast<int>(std::floor(gy - ey_c)), r1 = static_cast<int>(std::ceil(gy + ey_c));
  for (int r = r0; r <= r1; ++r) {
    const bool row_off = r < 0 || r >= map.height();
    for (int col = c0; col <= c1; ++col) {
      const bool off = row_off || col < 0 || col >= map.width();
      if (!off && !map.Occupied(static_cast<std::int64_t>(r) * map.width() + col)) continue;
      double wx, wy;
      map.GridToWorld(col + 0.5, r + 0.5, &wx, &wy);
      const double ex = wx - box.x, ey = wy - box.y;
      const double lx = c * ex + s * ey, ly = -s * ex + c * ey;
      if (std::fabs(lx) <= hx && std::fabs(ly) <= hy) return true;
    }
  }
  return false;
}

bool PathHitsMap(const OccupancyMap& map, const double* x, const double* y, const double* yaw, int first,
                 int n, double length, double width) {
  for (int j = first; j < n; ++j) {
    if (BoxHitsMap(map, OrientedBox{x[j], y[j], yaw[j], length, width})) return true;
  }
  return false;
}

}  // namespace gtos
