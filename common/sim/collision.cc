#include "common/sim/collision.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "common/core/sincos.h"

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

namespace {
bool PoseFinite(const OrientedBox& b) {
  return std::isfinite(b.x) && std::isfinite(b.y) && std::isfinite(b.yaw) && std::isfinite(b.length) &&
         std::isfinite(b.width);
}
}  // namespace

bool BoxHitsMapExact(const OccupancyMap& map, const OrientedBox& box) {
  if (!PoseFinite(box)) return true;  // a diverged state (a spin no car survives) is a crash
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

// What the shortcuts of a footprint test need for one box size on one map. Clearances come from
// the map's quarter-cell table q = floor(4 D): D lies in [q/4, q/4 + 1/4) cells (q < 255), and a
// point is at most half a cell diagonal (slack) from its cell's centre.
struct FootprintShape {
  double length, width, half_diag, slack, quarter;
  double rc;            // circumradius in cells + 1: the box is inside the map when its centre is
  double free_centre;   // centre clearance above this: no contact
  double hit_centre;    // centre clearance (upper bound) below this: contact (inscribed circle)
  int k;                // covering circles along the long axis
  double seg;           // their spacing
  double free_circle;   // every circle's clearance above this: no contact
  double hit_circle;    // one circle's clearance (upper bound) below this: contact
  FootprintShape(const OccupancyMap& map, double l, double w) : length(l), width(w) {
    const double res = map.resolution();
    half_diag = 0.5 * std::sqrt(l * l + w * w);
    slack = kHalfCellDiagonal * res;
    quarter = 0.25 * res;
    rc = half_diag * map.inv_resolution() + 1.0;
    free_centre = half_diag + slack;
    hit_centre = 0.5 * std::min(l, w) - slack - quarter;  // (q + 1) / 4 cells + slack < half width
    k = std::max(1, static_cast<int>(std::ceil(l / std::max(w, 1e-9))));
    seg = l / k;
    free_circle = 0.5 * std::sqrt(seg * seg + w * w) + slack;
    hit_circle = 0.5 * std::min(seg, w) - slack - quarter;
  }
  bool InsideMap(const OccupancyMap& map, double gx, double gy) const {
    return gx - rc >= 0 && gy - rc >= 0 && gx + rc < map.width() && gy + rc < map.height();
  }
};

// Decision from the quarter-cell clearance q at one point: 1 contact (the upper bound
// (q + 1) / 4 cells below `hit_below` + 1/4 cell, so that an obstacle cell centre lies within the
// box; or, at the box's own centre, q == 0: the centre in a wall or off the map, BoxHitsMap's
// definition), 0 free (`may_free` and the lower bound q / 4 cells above `free_above`), else 2.
inline int Classify(std::uint8_t q, double quarter, double free_above, double hit_below, bool may_free,
                    bool is_centre) {
  const double lo = q * quarter;
  if ((is_centre && q == 0) || (q < 255 && lo < hit_below)) return 1;
  return may_free && lo > free_above ? 0 : 2;
}

// The exact test with the heading's cos and sin: obstacle cells (and cells off the map) whose
// centre lies in the box. Row by row of the box's bounding rectangle in grid axes, only over the
// columns whose centres can lie in the box (the row's chord, widened by 1.5 cells; its ends move
// linearly from row to row), and there only at the obstacle bits of the map's bitmap and the
// cells off the map: the cells BoxHitsMapExact decides by their centre, the others are free or
// cannot have their centre inside the box.
bool ExactContact(const OccupancyMap& map, const OrientedBox& box, double c, double s, double gx, double gy) {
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
  // |-srs u + crs v| <= HY (widened by a cell): u between two lines in v for each condition
  // (no bound when the coefficient of u is ~0). Column of u: u + gx - 1/2.
  const double HX = hx * map.inv_resolution() + 1.0, HY = hy * map.inv_resolution() + 1.0;
  constexpr double kFar = 1e9;
  double lo_a = -kFar, hi_a = kFar, lo_b = -kFar, hi_b = kFar, dlo_a = 0, dhi_a = 0, dlo_b = 0, dhi_b = 0;
  const double v0 = r0 + 0.5 - gy;
  if (std::fabs(crs) >= 1e-6) {
    const double ia = 1.0 / crs;
    double p = (-HX - srs * v0) * ia, q = (HX - srs * v0) * ia;
    const double d = -srs * ia;
    if (p > q) std::swap(p, q);
    lo_a = p;
    hi_a = q;
    dlo_a = dhi_a = d;
  }
  if (std::fabs(srs) >= 1e-6) {
    const double ib = -1.0 / srs;
    double p = (-HY - crs * v0) * ib, q = (HY - crs * v0) * ib;
    const double d = -crs * ib;
    if (p > q) std::swap(p, q);
    lo_b = p;
    hi_b = q;
    dlo_b = dhi_b = d;
  }
  const int width = map.width(), height = map.height();
  auto inside = [&](int col, int row) {
    double wx, wy;
    map.GridToWorld(col + 0.5, row + 0.5, &wx, &wy);
    const double ex = wx - box.x, ey = wy - box.y;
    const double lx = c * ex + s * ey, ly = -s * ex + c * ey;
    return std::fabs(lx) <= hx && std::fabs(ly) <= hy;
  };
  for (int r = r0; r <= r1; ++r, lo_a += dlo_a, hi_a += dhi_a, lo_b += dlo_b, hi_b += dhi_b) {
    const double u_lo = std::max(lo_a, lo_b) - 0.5, u_hi = std::min(hi_a, hi_b) + 0.5;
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
    for (int w = a / 64; w <= b / 64; ++w) {
      std::uint64_t m = map.ObstacleWord(r, w);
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

// The covering circles of a box (heading cos c, sin s): 0 free, 1 contact, 2 undecided.
inline int CirclesTest(const OccupancyMap& map, const FootprintShape& f, double x, double y, double c, double s,
                       bool inside_map) {
  const std::uint8_t* clearance = map.clearance_quarters();
  bool all_free = true;
  for (int i = 0; i < f.k; ++i) {
    const double off = -0.5 * f.length + (i + 0.5) * f.seg;
    double gx, gy;
    const std::uint8_t q = clearance[CentreCell(map, x + c * off, y + s * off, &gx, &gy)];
    const int d = Classify(q, f.quarter, f.free_circle, f.hit_circle, inside_map, false);
    if (d == 1) return 1;
    all_free &= d == 0;
  }
  return all_free ? 0 : 2;
}

}  // namespace

bool BoxHitsMap(const OccupancyMap& map, const OrientedBox& box) {
  // A non-finite pose (the single-track model diverges when driven backwards above ~0.5 m/s)
  // would index the map with undefined integers: it counts as a crash instead.
  if (!PoseFinite(box)) return true;
  const FootprintShape f(map, box.length, box.width);
  double gx, gy;
  const std::uint8_t q = map.clearance_quarters()[CentreCell(map, box.x, box.y, &gx, &gy)];
  if (q == 0) return true;  // the centre in a wall (0 only there) or off the map
  // Shortcuts on the clearance (the distance transform does not see the map's edge: "free" only
  // inside the map): at the centre's cell, then at the centres of circles covering the box.
  const bool inside_map = f.InsideMap(map, gx, gy);
  const int centre = Classify(q, f.quarter, f.free_centre, f.hit_centre, inside_map, true);
  if (centre != 2) return centre == 1;
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  const int circles = CirclesTest(map, f, box.x, box.y, c, s, inside_map);
  if (circles != 2) return circles == 1;
  return ExactContact(map, box, c, s, gx, gy);
}

bool PathHitsMap(const OccupancyMap& map, const double* x, const double* y, const double* yaw, int first,
                 int n, double length, double width) {
  // BoxHitsMap's three stages, each over all poses before the next: the centre clearance of every
  // pose, the covering circles of the undecided ones (their headings' cos and sin in one batch),
  // the exact test of the rest in order. Contact anywhere ends the test; the answer is whether
  // BoxHitsMap is true at one of the poses.
  const FootprintShape f(map, length, width);
  const std::uint8_t* clearance = map.clearance_quarters();
  constexpr int kMax = 64;
  for (int j0 = first; j0 < n; j0 += kMax) {
    const int m = std::min(kMax, n - j0);
    int open[kMax], n_open = 0;
    double gx[kMax], gy[kMax];
    bool inside[kMax];
    for (int i = 0; i < m; ++i) {
      const int j = j0 + i;
      const std::uint8_t q = clearance[CentreCell(map, x[j], y[j], &gx[i], &gy[i])];
      inside[i] = f.InsideMap(map, gx[i], gy[i]);
      const int d = Classify(q, f.quarter, f.free_centre, f.hit_centre, inside[i], true);
      if (d == 1) return true;
      if (d == 2) open[n_open++] = i;
    }
    if (n_open == 0) continue;
    double th[kMax], sn[kMax], cs[kMax];
    for (int u = 0; u < n_open; ++u) th[u] = yaw[j0 + open[u]];
    SinCosBatch(th, sn, cs, n_open);
    int exact[kMax], n_exact = 0;
    for (int u = 0; u < n_open; ++u) {
      const int i = open[u];
      const int d = CirclesTest(map, f, x[j0 + i], y[j0 + i], cs[u], sn[u], inside[i]);
      if (d == 1) return true;
      if (d == 2) exact[n_exact++] = u;
    }
    for (int e = 0; e < n_exact; ++e) {
      const int u = exact[e], i = open[u], j = j0 + i;
      // The exact test uses libm's cos and sin of the heading, as BoxHitsMapExact.
      if (ExactContact(map, OrientedBox{x[j], y[j], yaw[j], length, width}, std::cos(yaw[j]), std::sin(yaw[j]),
                       gx[i], gy[i])) {
        return true;
      }
    }
  }
  return false;
}

}  // namespace gtos
