// A closed polyline with arc length: the reference line for Frenet coordinates (s, d).
// s runs in the driving direction from point 0; d > 0 is to the LEFT of the direction of travel.
#pragma once

#include <vector>

namespace gtos {

struct FrenetPoint {
  double s = 0.0;  // arc length in [0, length)
  double d = 0.0;  // signed lateral offset, + left
  int segment = 0; // index i of the segment [i, i+1) the point projects onto
};

class ClosedPolyline {
 public:
  ClosedPolyline() = default;
  // Points in order; the closing segment (last -> first) is implicit. A trailing copy of the
  // first point is dropped. Throws gtos::Error when fewer than 3 distinct points remain or two
  // consecutive points coincide.
  ClosedPolyline(std::vector<double> x, std::vector<double> y, const char* what = "polyline");

  int size() const { return static_cast<int>(x_.size()); }
  double length() const { return length_; }
  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& y() const { return y_; }
  const std::vector<double>& s() const { return s_; }  // s of each point, s[0] = 0
  const std::vector<double>& segment_lengths() const { return seg_len_; }  // i -> i+1, closing last

  // Global projection: nearest point over all segments.
  FrenetPoint Project(double x, double y) const;
  // Local projection: search segments within +-window of hint (wrapping). Callers that track a
  // moving point pass the previous segment; falls back to a global search when the result lies
  // on the window's edge.
  FrenetPoint ProjectNear(double x, double y, int hint, int window = 16) const;

  // Position and unit tangent at arc length s (any real s; wraps).
  void PointAt(double s, double* x, double* y) const;
  void TangentAt(double s, double* tx, double* ty) const;
  double HeadingAt(double s) const;
  int SegmentAt(double s) const;  // i with s_[i] <= wrap(s) < s_[i+1]
  double Wrap(double s) const;    // into [0, length)
  // Signed difference b - a wrapped into (-length/2, length/2].
  double Delta(double a, double b) const;

 private:
  FrenetPoint ProjectSegment(int i, double x, double y, double* dist2) const;
  // Squared distances to the segments of block b (kProjectBlock segments from b kProjectBlock).
  void BlockDistances(int b, double x, double y, double* d2) const;

  std::vector<double> x_, y_, s_;
  std::vector<double> tx_, ty_, seg_len_;  // per segment i -> i+1
  double length_ = 0.0;
  std::vector<double> box_x0_, box_x1_, box_y0_, box_y1_;  // per block of segments, for Project

 public:
  static constexpr int kProjectBlock = 32;
};

}  // namespace gtos
