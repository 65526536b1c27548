#include "common/sim/collision.h"

#include <algorithm>
#include <cmath>

namespace gtos {
namespace {

// A point and its cell centre are at most half a cell diagonal apart (with a 1e-4 cell margin
// that also covers the float rounding of the distance transform).
constexpr double kHalfCellDiagonal = 0.7072;

double HalfDiagonal(double length, double width) { return 0.5 * std::sqrt(length * length + width * width); }

}  // namespace

bool BoxesOverlap(const OrientedBox& a, const OrientedBox& b) {
  // Bounding circles first: most pairs are far apart. The bound is loosened by 1e-12 so that it
  // never decides a pair the exact test below would call touching.
  const double ra0 = HalfDiagonal(a.length, a.width), rb0 = HalfDiagonal(b.length, b.width);
  const double ddx = b.x - a.x, ddy = b.y - a.y;
  if (ddx * ddx + ddy * ddy > (ra0 + rb0) * (ra0 + rb0) * (1.0 + 1e-12)) return false;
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

bool BoxHitsMapExact(const OccupancyMap& map, const OrientedBox& box) {
  // Every cell of the box's bounding rectangle in grid axes, one by one.
  const std::int64_t centre = map.CellIndex(box.x, box.y);
  if (centre == map.sentinel_index() || map.Occupied(centre)) return true;
  double gx, gy;
  map.WorldToGrid(box.x, box.y, &gx, &gy);
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  const double hx = 0.5 * box.length, hy = 0.5 * box.width;
  const double rel = box.yaw - map.origin_yaw();
  const double cr = std::fabs(std::cos(rel)), sr = std::fabs(std::sin(rel));
  const double ex_c = (hx * cr + hy * sr) * map.inv_resolution() + 1.0;
  const double ey_c = (hx * sr + hy * cr) * map.inv_resolution() + 1.0;
  const int c0 = static_cast<int>(std::floor(gx - ex_c)), c1 = static_cast<int>(std::ceil(gx + ex_c));
  const int r0 = static_cast<int>(std::floor(gy - ey_c)), r1 = static_cast<int>(std::ceil(gy + ey_c));
  for (int r = r0; r <= r1; ++r) {
    for (int col = c0; col <= c1; ++col) {
      const bool off = r < 0 || r >= map.height() || col < 0 || col >= map.width();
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

bool BoxHitsMap(const OccupancyMap& map, const OrientedBox& box) {
  const std::int64_t centre = map.CellIndex(box.x, box.y);
  if (centre == map.sentinel_index() || map.Occupied(centre)) return true;
  const double half_diag = HalfDiagonal(box.length, box.width);
  double gx, gy;
  map.WorldToGrid(box.x, box.y, &gx, &gy);
  const double rc = half_diag * map.inv_resolution() + 1.0;
  const bool inside_map = gx - rc >= 0 && gy - rc >= 0 && gx + rc < map.width() && gy + rc < map.height();
  const double slack = kHalfCellDiagonal * map.resolution();
  // Fast paths (the distance transform does not see the map's edge: only inside the map). One
  // lookup: the clearance of the centre's cell exceeds the half diagonal.
  if (inside_map && static_cast<double>(map.DistanceCells(centre)) * map.resolution() > half_diag + slack) {
    return false;
  }
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  // Cover the box with k circles along its long axis; when the distance transform at every
  // circle's centre exceeds its radius (plus the half cell diagonal between a point and its cell
  // centre), no obstacle cell centre can lie inside the box.
  if (inside_map) {
    const int k = std::max(1, static_cast<int>(std::ceil(box.length / std::max(box.width, 1e-9))));
    const double seg = box.length / k;
    const double r = 0.5 * std::sqrt(seg * seg + box.width * box.width) + slack;
    bool clear = true;
    for (int i = 0; i < k && clear; ++i) {
      const double off = -0.5 * box.length + (i + 0.5) * seg;
      clear = map.DistanceMetres(box.x + c * off, box.y + s * off) > r;
    }
    if (clear) return false;
  }
  // Exact test: obstacle cells (and cells off the map) whose centre lies in the box. Row by row
  // of the box's bounding rectangle in grid axes, only over the columns whose centres can lie in
  // the box (the row's chord, widened by a cell); along the chord, a free cell with clearance D
  // (cells) proves the next ceil(D) - 1 cells free: they are skipped (never past the map's edge,
  // which the distance transform does not see). The cells visited are decided as in
  // BoxHitsMapExact; the others cannot contain an obstacle centre inside the box.
  const double hx = 0.5 * box.length, hy = 0.5 * box.width;
  const double rel = box.yaw - map.origin_yaw();
  const double crs = std::cos(rel), srs = std::sin(rel);
  const double cr = std::fabs(crs), sr = std::fabs(srs);
  const double ex_c = (hx * cr + hy * sr) * map.inv_resolution() + 1.0;
  const double ey_c = (hx * sr + hy * cr) * map.inv_resolution() + 1.0;
  const int c0 = static_cast<int>(std::floor(gx - ex_c)), c1 = static_cast<int>(std::ceil(gx + ex_c));
  const int r0 = static_cast<int>(std::floor(gy - ey_c)), r1 = static_cast<int>(std::ceil(gy + ey_c));
  // In grid units relative to the centre, (u, v) lies in the box when |crs u + srs v| <= HX and
  // |-srs u + crs v| <= HY; widened by one cell.
  const double HX = hx * map.inv_resolution() + 1.0, HY = hy * map.inv_resolution() + 1.0;
  const int width = map.width(), height = map.height();
  const std::uint8_t* occupied = map.occupied();
  const float* edt = map.edt_cells();
  for (int r = r0; r <= r1; ++r) {
    const double v = r + 0.5 - gy;
    double u_lo = -1e300, u_hi = 1e300;
    auto clip = [&](double a, double b, double h) {  // |a u + b| <= h
      if (std::fabs(a) < 1e-6) return;  // (almost) no dependence on u: no restriction
      double lo = (-h - b) / a, hi = (h - b) / a;
      if (lo > hi) std::swap(lo, hi);
      u_lo = std::max(u_lo, lo);
      u_hi = std::min(u_hi, hi);
    };
    clip(crs, srs * v, HX);
    clip(-srs, crs * v, HY);
    if (!(u_lo <= u_hi)) continue;
    const int col_lo = std::max(c0, static_cast<int>(std::max(-1e9, std::ceil(gx + u_lo - 0.5))));
    const int col_hi = std::min(c1, static_cast<int>(std::min(1e9, std::floor(gx + u_hi - 0.5))));
    const bool row_off = r < 0 || r >= height;
    int col = col_lo;
    while (col <= col_hi) {
      const bool off = row_off || col < 0 || col >= width;
      if (!off) {
        const std::int64_t idx = static_cast<std::int64_t>(r) * width + col;
        if (!occupied[idx]) {
          const float d = std::min(edt[idx], static_cast<float>(col_hi - col + 1));
          col = std::min(col + std::max(1, static_cast<int>(std::ceil(d - 1e-3f))), width);
          continue;
        }
      }
      double wx, wy;
      map.GridToWorld(col + 0.5, r + 0.5, &wx, &wy);
      const double ex = wx - box.x, ey = wy - box.y;
      const double lx = c * ex + s * ey, ly = -s * ex + c * ey;
      if (std::fabs(lx) <= hx && std::fabs(ly) <= hy) return true;
      ++col;
    }
  }
  return false;
}

bool PathHitsMap(const OccupancyMap& map, const double* x, const double* y, const double* yaw, int first,
                 int n, double length, double width) {
  if (first >= n) return false;
  // Pretest on the distance transform at each pose's centre cell: clearance D (m) of that cell,
  // e = half cell diagonal. D > half diagonal + e (circle inside the map): no contact;
  // D + e < half width (or the centre in a wall or off the map): contact, since an obstacle cell
  // centre then lies in the inscribed circle. Only the poses in between are tested exactly, in
  // order; the answer is BoxHitsMap's at every pose.
  constexpr int kMax = 64;
  const double res = map.resolution(), inv_res = map.inv_resolution();
  const double half_diag = HalfDiagonal(length, width);
  const double slack = kHalfCellDiagonal * res;
  const double free_above = half_diag + slack;
  const double hit_below = 0.5 * std::min(length, width) - slack;
  const double rc = half_diag * inv_res + 1.0;
  const double wlim = map.width() - rc, hlim = map.height() - rc;
  const float* edt = map.edt_cells();
  const std::int64_t sentinel = map.sentinel_index();
  for (int j0 = first; j0 < n; j0 += kMax) {
    const int m = std::min(kMax, n - j0);
    std::uint8_t state[kMax];  // 0 free, 1 contact, 2 undecided
    bool any_hit = false;
    for (int i = 0; i < m; ++i) {
      double gx, gy;
      map.WorldToGrid(x[j0 + i], y[j0 + i], &gx, &gy);
      const double fc = std::floor(gx), fr = std::floor(gy);
      const bool in = fc >= 0 && fr >= 0 && fc < map.width() && fr < map.height();
      const std::int64_t idx = in ? static_cast<std::int64_t>(fr) * map.width() + static_cast<std::int64_t>(fc) : sentinel;
      const double d = static_cast<double>(edt[idx]) * res;
      const bool inside = gx >= rc && gy >= rc && gx < wlim && gy < hlim;
      const bool hit = d == 0.0 || d < hit_below;
      const bool free = inside && d > free_above;
      state[i] = hit ? 1 : (free ? 0 : 2);
      any_hit |= hit;
    }
    if (any_hit) return true;
    for (int i = 0; i < m; ++i) {
      if (state[i] == 2 && BoxHitsMap(map, OrientedBox{x[j0 + i], y[j0 + i], yaw[j0 + i], length, width})) return true;
    }
  }
  return false;
}

}  // namespace gtos
