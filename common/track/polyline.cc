#include "common/track/polyline.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "common/core/error.h"

namespace gtos {

ClosedPolyline::ClosedPolyline(std::vector<double> x, std::vector<double> y, const char* what)
    : x_(std::move(x)), y_(std::move(y)) {
  GTOS_CHECK(x_.size() == y_.size(), "x/y size mismatch");
  if (x_.size() >= 2 && std::hypot(x_.back() - x_.front(), y_.back() - y_.front()) < 1e-9) {
    x_.pop_back();
    y_.pop_back();
  }
  const int n = size();
  if (n < 3) {
    throw Error(std::string(what) + ": needs at least 3 distinct points for a closed loop, got " +
                std::to_string(n));
  }
  s_.resize(n);
  tx_.resize(n);
  ty_.resize(n);
  seg_len_.resize(n);
  double s = 0.0;
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    const double dx = x_[j] - x_[i], dy = y_[j] - y_[i];
    const double len = std::hypot(dx, dy);
    if (!(len > 1e-9)) {
      throw Error(std::string(what) + ": points " + std::to_string(i) + " and " +
                  std::to_string(j) + " coincide (remove duplicate rows)");
    }
    s_[i] = s;
    seg_len_[i] = len;
    tx_[i] = dx / len;
    ty_[i] = dy / len;
    s += len;
  }
  length_ = s;
  // Bounding boxes of the projection's blocks of segments (segment i: points i and i + 1).
  for (int i0 = 0; i0 < n; i0 += kProjectBlock) {
    double x0 = x_[i0], x1 = x_[i0], y0 = y_[i0], y1 = y_[i0];
    for (int i = i0; i < std::min(n, i0 + kProjectBlock); ++i) {
      const int j = (i + 1) % n;
      x0 = std::min({x0, x_[i], x_[j]});
      x1 = std::max({x1, x_[i], x_[j]});
      y0 = std::min({y0, y_[i], y_[j]});
      y1 = std::max({y1, y_[i], y_[j]});
    }
    box_x0_.push_back(x0);
    box_x1_.push_back(x1);
    box_y0_.push_back(y0);
    box_y1_.push_back(y1);
  }
}

double ClosedPolyline::Wrap(double s) const {
  s = std::fmod(s, length_);
  if (s < 0.0) s += length_;
  if (s >= length_) s = 0.0;
  return s;
}

double ClosedPolyline::Delta(double a, double b) const {
  double d = std::fmod(b - a, length_);
  if (d > 0.5 * length_) d -= length_;
  if (d <= -0.5 * length_) d += length_;
  return d;
}

int ClosedPolyline::SegmentAt(double s) const {
  s = Wrap(s);
  auto it = std::upper_bound(s_.begin(), s_.end(), s);
  return static_cast<int>(it - s_.begin()) - 1;
}

void ClosedPolyline::PointAt(double s, double* x, double* y) const {
  s = Wrap(s);
  const int i = SegmentAt(s);
  const double t = s - s_[i];
  *x = x_[i] + tx_[i] * t;
  *y = y_[i] + ty_[i] * t;
}

void ClosedPolyline::TangentAt(double s, double* tx, double* ty) const {
  const int i = SegmentAt(s);
  *tx = tx_[i];
  *ty = ty_[i];
}

double ClosedPolyline::HeadingAt(double s) const {
  const int i = SegmentAt(s);
  return std::atan2(ty_[i], tx_[i]);
}

namespace {

constexpr int kBlock = ClosedPolyline::kProjectBlock;

// Squared distance from (x, y) to the segment from (x0, y0) along the unit tangent (tx, ty) for
// len; *t: the arc length of the nearest point along it.
inline double SegmentDistance2(double x0, double y0, double tx, double ty, double len, double x, double y,
                               double* t) {
  const double ex = x - x0, ey = y - y0;
  *t = std::clamp(ex * tx + ey * ty, 0.0, len);
  const double qx = ex - *t * tx, qy = ey - *t * ty;
  return qx * qx + qy * qy;
}

}  // namespace

FrenetPoint ClosedPolyline::ProjectSegment(int i, double x, double y, double* dist2) const {
  const double px = x - x_[i], py = y - y_[i];
  double t;
  *dist2 = SegmentDistance2(x_[i], y_[i], tx_[i], ty_[i], seg_len_[i], x, y, &t);
  FrenetPoint f;
  f.segment = i;
  f.s = s_[i] + t;
  if (f.s >= length_) f.s -= length_;
  // Signed lateral offset: cross(tangent, p - origin).
  const double cross = tx_[i] * py - ty_[i] * px;
  const double d = std::sqrt(*dist2);
  f.d = cross >= 0.0 ? d : -d;
  return f;
}

void ClosedPolyline::BlockDistances(int b, double x, double y, double* d2) const {
  const int i0 = b * kBlock, m = std::min(kBlock, size() - i0);
  const double *px = x_.data(), *py = y_.data(), *tx = tx_.data(), *ty = ty_.data(), *len = seg_len_.data();
  for (int j = 0; j < m; ++j) {
    const int i = i0 + j;
    double t;
    d2[j] = SegmentDistance2(px[i], py[i], tx[i], ty[i], len[i], x, y, &t);
  }
}

FrenetPoint ClosedPolyline::Project(double x, double y) const {
  // The first segment at the smallest squared distance (ProjectSegment's arithmetic), projected
  // once. Segments come in blocks with bounding boxes: the block nearest to the point first, then
  // every other block unless its box is farther than the best so far (by more than 1e-9 m^2, far
  // above the roundings), so that no skipped segment could be as near; equal distances go to the
  // lower index. The same answer as projecting onto every segment in order.
  const int nb = static_cast<int>(box_x0_.size());
  auto box_d2 = [&](int b) {
    const double dx = std::max({box_x0_[b] - x, 0.0, x - box_x1_[b]});
    const double dy = std::max({box_y0_[b] - y, 0.0, y - box_y1_[b]});
    return dx * dx + dy * dy;
  };
  double best_d2 = std::numeric_limits<double>::infinity();
  int best = -1;
  double d2[kBlock];
  auto scan = [&](int b) {
    BlockDistances(b, x, y, d2);
    const int i0 = b * kBlock, m = std::min(kBlock, size() - i0);
    for (int j = 0; j < m; ++j) {
      if (d2[j] < best_d2 || (d2[j] == best_d2 && i0 + j < best)) {
        best_d2 = d2[j];
        best = i0 + j;
      }
    }
  };
  int first = 0;
  double first_d2 = std::numeric_limits<double>::infinity();
  for (int b = 0; b < nb; ++b) {
    const double d = box_d2(b);
    if (d < first_d2) {
      first_d2 = d;
      first = b;
    }
  }
  scan(first);
  for (int b = 0; b < nb; ++b) {
    if (b == first || !(box_d2(b) <= best_d2 + 1e-9)) continue;
    scan(b);
  }
  if (best < 0) return FrenetPoint{};  // a non-finite query: the plain loop keeps no segment either
  double d2_best;
  return ProjectSegment(best, x, y, &d2_best);
}

FrenetPoint ClosedPolyline::ProjectNear(double x, double y, int hint, int window) const {
  const int n = size();
  if (2 * window + 1 >= n) return Project(x, y);
  FrenetPoint best;
  double best_d2 = std::numeric_limits<double>::infinity();
  int best_k = 0;
  for (int k = -window; k <= window; ++k) {
    const int i = ((hint + k) % n + n) % n;
    double d2;
    FrenetPoint f = ProjectSegment(i, x, y, &d2);
    if (d2 < best_d2) {
      best_d2 = d2;
      best = f;
      best_k = k;
    }
  }
  if (best_k == -window || best_k == window) return Project(x, y);
  return best;
}

}  // namespace gtos
