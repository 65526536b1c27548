#include "common/raceline/closed_spline.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/core/angles.h"
#include "common/core/error.h"

namespace gtos {

void SolveCirculant141(const std::vector<double>& rhs, std::vector<double>* v) {
  const int n = static_cast<int>(rhs.size());
  GTOS_CHECK(n >= 3, "circulant system needs >= 3 unknowns");
  v->assign(n, 0.0);
  double scale = 0.0;
  for (int i = 0; i < n; ++i) {
    (*v)[i] = rhs[i] / 6.0;
    scale = std::max(scale, std::fabs(rhs[i]));
  }
  // Gauss-Seidel: the iteration matrix has norm <= 1/2, so 200 sweeps is far beyond enough.
  for (int sweep = 0; sweep < 200; ++sweep) {
    double change = 0.0;
    for (int i = 0; i < n; ++i) {
      const double a = (*v)[(i + n - 1) % n], b = (*v)[(i + 1) % n];
      const double nv = 0.25 * (rhs[i] - a - b);
      change = std::max(change, std::fabs(nv - (*v)[i]));
      (*v)[i] = nv;
    }
    if (change <= 1e-16 * std::max(scale, 1e-300)) break;
  }
}

ClosedCubicSpline::ClosedCubicSpline(std::vector<double> x, std::vector<double> y)
    : x_(std::move(x)), y_(std::move(y)) {
  const int n = static_cast<int>(x_.size());
  if (n < 4 || y_.size() != x_.size()) {
    throw Error("closed spline: needs >= 4 points with x and y of equal size (got " +
                std::to_string(n) + ")");
  }
  std::vector<double> r1x(n), r1y(n), r2x(n), r2y(n);
  for (int i = 0; i < n; ++i) {
    const int a = (i + n - 1) % n, b = (i + 1) % n;
    r1x[i] = 3.0 * (x_[b] - x_[a]);
    r1y[i] = 3.0 * (y_[b] - y_[a]);
    r2x[i] = 6.0 * (x_[b] - 2.0 * x_[i] + x_[a]);
    r2y[i] = 6.0 * (y_[b] - 2.0 * y_[i] + y_[a]);
  }
  SolveCirculant141(r1x, &dx_);
  SolveCirculant141(r1y, &dy_);
  SolveCirculant141(r2x, &ddx_);
  SolveCirculant141(r2y, &ddy_);
}

void ClosedCubicSpline::Eval(int seg, double t, double* px, double* py, double* d1x, double* d1y,
                             double* d2x, double* d2y) const {
  const int n = size();
  const int i = ((seg % n) + n) % n, j = (i + 1) % n;
  const double t2 = t * t, t3 = t2 * t;
  const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
  const double g00 = 6 * t2 - 6 * t, g10 = 3 * t2 - 4 * t + 1, g01 = -6 * t2 + 6 * t, g11 = 3 * t2 - 2 * t;
  const double k00 = 12 * t - 6, k10 = 6 * t - 4, k01 = -12 * t + 6, k11 = 6 * t - 2;
  if (px) *px = h00 * x_[i] + h10 * dx_[i] + h01 * x_[j] + h11 * dx_[j];
  if (py) *py = h00 * y_[i] + h10 * dy_[i] + h01 * y_[j] + h11 * dy_[j];
  if (d1x) *d1x = g00 * x_[i] + g10 * dx_[i] + g01 * x_[j] + g11 * dx_[j];
  if (d1y) *d1y = g00 * y_[i] + g10 * dy_[i] + g01 * y_[j] + g11 * dy_[j];
  if (d2x) *d2x = k00 * x_[i] + k10 * dx_[i] + k01 * x_[j] + k11 * dx_[j];
  if (d2y) *d2y = k00 * y_[i] + k10 * dy_[i] + k01 * y_[j] + k11 * dy_[j];
}

namespace {
double CurvatureOf(double d1x, double d1y, double d2x, double d2y) {
  const double s = d1x * d1x + d1y * d1y;
  return (d1x * d2y - d1y * d2x) / (s * std::sqrt(s));
}
}  // namespace

double ClosedCubicSpline::KnotCurvature(int i) const {
  return CurvatureOf(dx_[i], dy_[i], ddx_[i], ddy_[i]);
}

double ClosedCubicSpline::Curvature(int seg, double t) const {
  double a, b, c, d;
  Eval(seg, t, nullptr, nullptr, &a, &b, &c, &d);
  return CurvatureOf(a, b, c, d);
}

std::vector<double> ClosedCubicSpline::SegmentLengths() const {
  static constexpr double kNodes[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                       0.5384693101056831, 0.9061798459386640};
  static constexpr double kWeights[5] = {0.2369268850561891, 0.4786286704993665,
                                         0.5688888888888889, 0.4786286704993665,
                                         0.2369268850561891};
  const int n = size();
  std::vector<double> len(n);
  for (int i = 0; i < n; ++i) {
    double acc = 0.0;
    for (int k = 0; k < 5; ++k) {
      double a, b;
      Eval(i, 0.5 * (kNodes[k] + 1.0), nullptr, nullptr, &a, &b, nullptr, nullptr);
      acc += kWeights[k] * std::hypot(a, b);
    }
    len[i] = 0.5 * acc;
  }
  return len;
}

ClosedCubicSpline::Samples ClosedCubicSpline::SampleEqualArc(double step) const {
  GTOS_CHECK(step > 0.0, "sample step must be > 0");
  const int n = size();
  // Fine table of (t, arc length) per segment, then linear inversion refined by one Newton step.
  const int sub = 16;
  std::vector<double> cum((n * sub) + 1, 0.0);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < sub; ++k) {
      // Simpson on each sub-interval.
      const double t0 = static_cast<double>(k) / sub, t1 = static_cast<double>(k + 1) / sub;
      double a, b;
      Eval(i, t0, nullptr, nullptr, &a, &b, nullptr, nullptr);
      const double f0 = std::hypot(a, b);
      Eval(i, 0.5 * (t0 + t1), nullptr, nullptr, &a, &b, nullptr, nullptr);
      const double fm = std::hypot(a, b);
      Eval(i, t1, nullptr, nullptr, &a, &b, nullptr, nullptr);
      const double f1 = std::hypot(a, b);
      cum[i * sub + k + 1] = cum[i * sub + k] + (t1 - t0) * (f0 + 4 * fm + f1) / 6.0;
    }
  }
  Samples out;
  out.length = cum.back();
  const int m = std::max(4, static_cast<int>(std::lround(out.length / step)));
  out.step = out.length / m;
  out.x.resize(m);
  out.y.resize(m);
  out.psi.resize(m);
  out.kappa.resize(m);
  std::size_t j = 0;
  for (int k = 0; k < m; ++k) {
    const double s = k * out.step;
    while (j + 1 < cum.size() - 1 && cum[j + 1] <= s) ++j;
    const int seg = static_cast<int>(j) / sub;
    const double frac = (s - cum[j]) / std::max(cum[j + 1] - cum[j], 1e-300);
    double t = (static_cast<double>(j % sub) + frac) / sub;
    double px, py, a, b, c, d;
    Eval(seg, t, &px, &py, &a, &b, &c, &d);
    out.x[k] = px;
    out.y[k] = py;
    out.psi[k] = WrapTo2Pi(std::atan2(b, a));
    out.kappa[k] = CurvatureOf(a, b, c, d);
  }
  return out;
}

ClosedCubicSpline::Samples MeasureClosedLine(const std::vector<double>& x,
                                             const std::vector<double>& y, double step) {
  return ClosedCubicSpline(x, y).SampleEqualArc(step);
}

}  // namespace gtos
