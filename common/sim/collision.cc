#include "common/sim/collision.h"

#include <algorithm>
#include <bit>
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

namespace {

// The centre's cell index (sentinel off the map) and grid coordinates.
inline std::int64_t CentreCell(const OccupancyMap& map, double x, double y, double* gx, double* gy) {
  map.WorldToGrid(x, y, gx, gy);
  const double c = std::floor(*gx), r = std::floor(*gy);
  if (c < 0 || r < 0 || c >= map.width() || r >= map.height()) return map.sentinel_index();
  return static_cast<std::int64_t>(r) * map.width() + static_cast<std::int64_t>(c);
}

// Clearance (m) of the cell holding a world point, rounded down to quarter cells (0 in walls and
// off the map): a lower bound of the distance transform there.
inline double ClearanceBelow(const OccupancyMap& map, double x, double y) {
  double gx, gy;
  return map.clearance_quarters()[CentreCell(map, x, y, &gx, &gy)] * (0.25 * map.resolution());
}

}  // namespace

bool BoxHitsMap(const OccupancyMap& map, const OrientedBox& box) {
  double gx, gy;
  const std::int64_t centre = CentreCell(map, box.x, box.y, &gx, &gy);
  const std::uint8_t* clearance = map.clearance_quarters();
  if (clearance[centre] == 0) return true;  // the centre in a wall (0 only there) or off the map
  const double half_diag = HalfDiagonal(box.length, box.width);
  const double rc = half_diag * map.inv_resolution() + 1.0;
  const bool inside_map = gx - rc >= 0 && gy - rc >= 0 && gx + rc < map.width() && gy + rc < map.height();
  const double res = map.resolution();
  const double slack = kHalfCellDiagonal * res;
  // Fast paths (the distance transform does not see the map's edge: only inside the map), on
  // the clearance rounded down to quarter cells (a lower bound). One lookup: the clearance of the
  // centre's cell exceeds the half diagonal.
  if (inside_map && clearance[centre] * (0.25 * res) > half_diag + slack) return false;
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  // Cover the box with k circles along its long axis; when the clearance at every circle's
  // centre exceeds its radius (plus the half cell diagonal between a point and its cell centre),
  // no obstacle cell centre can lie inside the box.
  if (inside_map) {
    const int k = std::max(1, static_cast<int>(std::ceil(box.length / std::max(box.width, 1e-9))));
    const double seg = box.length / k;
    const double r = 0.5 * std::sqrt(seg * seg + box.width * box.width) + slack;
    bool clear = true;
    for (int i = 0; i < k && clear; ++i) {
      const double off = -0.5 * box.length + (i + 0.5) * seg;
      clear = ClearanceBelow(map, box.x + c * off, box.y + s * off) > r;
    }
    if (clear) return false;
  }
  // Exact test: obstacle cells (and cells off the map) whose centre lies in the box. Row by row
  // of the box's bounding rectangle in grid axes, only over the columns whose centres can lie in
  // the box (the row's chord, widened by a cell), and there only at the obstacle cells (bits of
  // the map's obstacle bitmap) and the cells off the map. Those are decided as in
  // BoxHitsMapExact; the others are free or cannot have their centre inside the box.
  const double hx = 0.5 * box.length, hy = 0.5 * box.width;
  // cos and sin of the box's heading in the grid frame (only bounds depend on them).
  const double crs = c * map.origin_cos() + s * map.origin_sin();
  const double srs = s * map.origin_cos() - c * map.origin_sin();
  const double cr = std::fabs(crs), sr = std::fabs(srs);
  const double ex_c = (hx * cr + hy * sr) * map.inv_resolution() + 1.0;
  const double ey_c = (hx * sr + hy * cr) * map.inv_resolution() + 1.0;
  const int c0 = static_cast<int>(std::floor(gx - ex_c)), c1 = static_cast<int>(std::ceil(gx + ex_c));
  const int r0 = static_cast<int>(std::floor(gy - ey_c)), r1 = static_cast<int>(std::ceil(gy + ey_c));
  // In grid units relative to the centre, (u, v) lies in the box when |crs u + srs v| <= HX and
  // |-srs u + crs v| <= HY; widened by one cell (and the chord by half a cell more).
  const double HX = hx * map.inv_resolution() + 1.0, HY = hy * map.inv_resolution() + 1.0;
  const bool use_a = std::fabs(crs) >= 1e-6, use_b = std::fabs(srs) >= 1e-6;  // else no bound on u
  const double ia = use_a ? 1.0 / crs : 0.0, ib = use_b ? -1.0 / srs : 0.0;
  const int width = map.width(), height = map.height(), words = map.bit_words_per_row();
  const std::uint64_t* bits = map.obstacle_bits();
  auto inside = [&](int col, int row) {
    double wx, wy;
    map.GridToWorld(col + 0.5, row + 0.5, &wx, &wy);
    const double ex = wx - box.x, ey = wy - box.y;
    const double lx = c * ex + s * ey, ly = -s * ex + c * ey;
    return std::fabs(lx) <= hx && std::fabs(ly) <= hy;
  };
  for (int r = r0; r <= r1; ++r) {
    const double v = r + 0.5 - gy;
    double u_lo = -1e9, u_hi = 1e9;
    if (use_a) {  // |crs u + srs v| <= HX
      double lo = (-HX - srs * v) * ia, hi = (HX - srs * v) * ia;
      if (lo > hi) std::swap(lo, hi);
      u_lo = std::max(u_lo, lo - 0.5);
      u_hi = std::min(u_hi, hi + 0.5);
    }
    if (use_b) {  // |-srs u + crs v| <= HY
      double lo = (-HY - crs * v) * ib, hi = (HY - crs * v) * ib;
      if (lo > hi) std::swap(lo, hi);
      u_lo = std::max(u_lo, lo - 0.5);
      u_hi = std::min(u_hi, hi + 0.5);
    }
    if (!(u_lo <= u_hi)) continue;
    const int col_lo = std::max(c0, static_cast<int>(std::ceil(gx + u_lo - 0.5)));
    const int col_hi = std::min(c1, static_cast<int>(std::floor(gx + u_hi - 0.5)));
    if (col_lo > col_hi) continue;
    if (r < 0 || r >= height) {  // a row off the map: every cell counts
      for (int col = col_lo; col <= col_hi; ++col) {
        if (inside(col, r)) return true;
      }
      continue;
    }
    for (int col = col_lo; col <= std::min(col_hi, -1); ++col) {
      if (inside(col, r)) return true;
    }
    for (int col = std::max(col_lo, width); col <= col_hi; ++col) {
      if (inside(col, r)) return true;
    }
    const int a = std::max(col_lo, 0), b = std::min(col_hi, width - 1);
    if (a > b) continue;
    const std::uint64_t* row_bits = bits + static_cast<std::int64_t>(r) * words;
    for (int w = a / 64; w <= b / 64; ++w) {
      std::uint64_t m = row_bits[w];
      const int lo = std::max(a - 64 * w, 0), hi = std::min(b - 64 * w, 63);  // bits lo..hi
      m &= ~std::uint64_t{0} << lo;
      if (hi < 63) m &= (std::uint64_t{1} << (hi + 1)) - 1;
      while (m != 0) {
        if (inside(64 * w + std::countr_zero(m), r)) return true;
        m &= m - 1;
      }
    }
  }
  return false;
}

bool PathHitsMap(const OccupancyMap& map, const double* x, const double* y, const double* yaw, int first,
                 int n, double length, double width) {
  if (first >= n) return false;
  // Pretest on the clearance (rounded down to quarter cells: D <= true clearance < D + 1/4 cell)
  // at each pose's centre cell, e = half cell diagonal: D > half diagonal + e (circle inside the
  // map): no contact; the centre in a wall or off the map, or D + 1/4 cell + e < half width (D
  // not saturated): contact, since an obstacle cell centre then lies in the inscribed circle.
  // Only the poses in between are tested exactly, in order; the answer is BoxHitsMap's at every
  // pose.
  constexpr int kMax = 64;
  const double res = map.resolution();
  const double half_diag = HalfDiagonal(length, width);
  const double slack = kHalfCellDiagonal * res;
  const double free_above = half_diag + slack;
  const double quarter = 0.25 * res;
  const double hit_below = 0.5 * std::min(length, width) - slack - quarter;
  const double rc = half_diag * map.inv_resolution() + 1.0;
  const double wlim = map.width() - rc, hlim = map.height() - rc;
  const std::uint8_t* clearance = map.clearance_quarters();
  for (int j0 = first; j0 < n; j0 += kMax) {
    const int m = std::min(kMax, n - j0);
    std::uint8_t state[kMax];  // 0 free, 1 contact, 2 undecided
    bool any_hit = false;
    for (int i = 0; i < m; ++i) {
      double gx, gy;
      const std::int64_t idx = CentreCell(map, x[j0 + i], y[j0 + i], &gx, &gy);
      const std::uint8_t q = clearance[idx];
      const double d = q * quarter;
      const bool in = gx >= rc && gy >= rc && gx < wlim && gy < hlim;
      const bool hit = q == 0 || (q < 255 && d < hit_below);
      const bool free = in && d > free_above;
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
