// Closed interpolating cubic spline with one segment per point and a uniform parameter
// t ∈ [0, 1] per segment (C² at every knot, periodic). Knot derivatives D (first) and M (second)
// satisfy the circulant systems
//   D[i-1] + 4 D[i] + D[i+1] = 3 (p[i+1] - p[i-1]),   M[i-1] + 4 M[i] + M[i+1] = 6 (p[i+1] - 2 p[i] + p[i-1]).
// Used for the reference line of the minimum-curvature QP, the optimized line, and to measure
// curvature the same way on any line (so that two lines are compared fairly).
#pragma once

#include <vector>

namespace gtos {

// Solves the periodic system v[i-1] + 4 v[i] + v[i+1] = rhs[i] (diagonally dominant; Gauss-Seidel
// to machine precision).
void SolveCirculant141(const std::vector<double>& rhs, std::vector<double>* v);

class ClosedCubicSpline {
 public:
  ClosedCubicSpline() = default;
  // Points in order, the closing segment implicit. Throws gtos::Error when fewer than 4 points.
  ClosedCubicSpline(std::vector<double> x, std::vector<double> y);

  int size() const { return static_cast<int>(x_.size()); }
  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& y() const { return y_; }
  const std::vector<double>& dx() const { return dx_; }  // dP/dt at the knots
  const std::vector<double>& dy() const { return dy_; }
  const std::vector<double>& ddx() const { return ddx_; }  // d²P/dt² at the knots
  const std::vector<double>& ddy() const { return ddy_; }

  // Position, first and second derivative (w.r.t. t) on segment seg at t ∈ [0, 1].
  void Eval(int seg, double t, double* px, double* py, double* d1x, double* d1y, double* d2x,
            double* d2y) const;
  // Signed curvature (+ left turn) at the knots / at (seg, t).
  double KnotCurvature(int i) const;
  double Curvature(int seg, double t) const;

  // Arc length of each segment (Gauss-Legendre, 5 points).
  std::vector<double> SegmentLengths() const;

  // Samples at (approximately exactly) equal arc-length steps of about `step` (the step is
  // adjusted so that a whole number fits the loop): positions, heading (atan2 of the tangent)
  // and curvature. Returns the step used.
  struct Samples {
    std::vector<double> x, y, psi, kappa;
    double step = 0.0, length = 0.0;
  };
  Samples SampleEqualArc(double step) const;

 private:
  std::vector<double> x_, y_, dx_, dy_, ddx_, ddy_;
};

// Curvature and derivatives of a closed point sequence measured one way for every line: an
// interpolating ClosedCubicSpline through the points, sampled at equal arc steps `step`.
ClosedCubicSpline::Samples MeasureClosedLine(const std::vector<double>& x,
                                             const std::vector<double>& y, double step);

}  // namespace gtos
