#include "common/sim/collision.h"

#include <algorithm>
#include <cmath>

namespace gtos {

bool BoxesOverlap(const OrientedBox& a, const OrientedBox& b) {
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
  // Cell centres are at most half a cell diagonal from any point of their cell.
  const double slack = 0.7072 * map.resolution();
  double gx, gy;
  map.WorldToGrid(box.x, box.y, &gx, &gy);
  const double rc = half_diag * map.inv_resolution() + 1.0;
  const bool inside_map = gx - rc >= 0 && gy - rc >= 0 && gx + rc < map.width() && gy + rc < map.height();
  if (inside_map && map.DistanceCells(centre) * map.resolution() > half_diag + slack) return false;
  // Exact test: every cell whose centre may lie in the box.
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  const double hx = 0.5 * box.length, hy = 0.5 * box.width;
  const int c0 = static_cast<int>(std::floor(gx - rc)), c1 = static_cast<int>(std::ceil(gx + rc));
  const int r0 = static_cast<int>(std::floor(gy - rc)), r1 = static_cast<int>(std::ceil(gy + rc));
  for (int r = r0; r <= r1; ++r) {
    for (int col = c0; col <= c1; ++col) {
      double wx, wy;
      map.GridToWorld(col + 0.5, r + 0.5, &wx, &wy);
      const double ex = wx - box.x, ey = wy - box.y;
      const double lx = c * ex + s * ey, ly = -s * ex + c * ey;
      if (std::fabs(lx) > hx || std::fabs(ly) > hy) continue;
      if (col < 0 || r < 0 || col >= map.width() || r >= map.height()) return true;
      if (map.Occupied(static_cast<std::int64_t>(r) * map.width() + col)) return true;
    }
  }
  return false;
}

}  // namespace gtos
