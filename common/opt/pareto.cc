#include "common/opt/pareto.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "common/core/error.h"

namespace gtos::opt {

bool Dominates(std::span<const double> a, std::span<const double> b) {
  GTOS_CHECK(a.size() == b.size(), "objective vectors of different length");
  bool strictly = false;
  for (std::size_t j = 0; j < a.size(); ++j) {
    if (a[j] > b[j]) return false;
    if (a[j] < b[j]) strictly = true;
  }
  return strictly;
}

bool Dominates(const Eigen::MatrixXd& f, Eigen::Index a, Eigen::Index b) {
  bool strictly = false;
  for (Eigen::Index j = 0; j < f.cols(); ++j) {
    if (f(a, j) > f(b, j)) return false;
    if (f(a, j) < f(b, j)) strictly = true;
  }
  return strictly;
}

std::vector<std::vector<int>> NonDominatedSort(const Eigen::MatrixXd& f) {
  const int n = static_cast<int>(f.rows());
  std::vector<std::vector<int>> dominated_by_me(static_cast<std::size_t>(n));
  std::vector<int> count(static_cast<std::size_t>(n), 0);  // how many dominate i
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      if (Dominates(f, a, b)) {
        dominated_by_me[static_cast<std::size_t>(a)].push_back(b);
        ++count[static_cast<std::size_t>(b)];
      } else if (Dominates(f, b, a)) {
        dominated_by_me[static_cast<std::size_t>(b)].push_back(a);
        ++count[static_cast<std::size_t>(a)];
      }
    }
  }
  std::vector<std::vector<int>> fronts;
  std::vector<int> current;
  for (int i = 0; i < n; ++i)
    if (count[static_cast<std::size_t>(i)] == 0) current.push_back(i);
  while (!current.empty()) {
    std::vector<int> next;
    for (int i : current)
      for (int j : dominated_by_me[static_cast<std::size_t>(i)])
        if (--count[static_cast<std::size_t>(j)] == 0) next.push_back(j);
    std::sort(next.begin(), next.end());
    fronts.push_back(std::move(current));
    current = std::move(next);
  }
  return fronts;
}

std::vector<int> ParetoFront(const Eigen::MatrixXd& f) {
  const int n = static_cast<int>(f.rows());
  std::vector<int> front;
  if (f.cols() != 2) {
    for (int i = 0; i < n; ++i) {
      bool dominated = false;
      for (int j = 0; j < n && !dominated; ++j) dominated = j != i && Dominates(f, j, i);
      if (!dominated) front.push_back(i);
    }
    return front;
  }
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (f(a, 0) != f(b, 0)) return f(a, 0) < f(b, 0);
    if (f(a, 1) != f(b, 1)) return f(a, 1) < f(b, 1);
    return a < b;
  });
  // Sweep by (f_1, f_2): a point is dominated iff an earlier one has a smaller f_2, or the same
  // f_2 with a smaller f_1. Exact duplicates of a kept point are kept.
  bool any = false;
  double best2 = 0.0, best2_f1 = 0.0;
  for (int i : order) {
    if (!any || f(i, 1) < best2) {
      front.push_back(i);
      best2 = f(i, 1);
      best2_f1 = f(i, 0);
      any = true;
    } else if (f(i, 1) == best2 && f(i, 0) == best2_f1) {
      front.push_back(i);
    }
  }
  std::sort(front.begin(), front.end());
  return front;
}

namespace {

double SweepArea(std::vector<Point2>& pts, const Point2& ref) {
  std::sort(pts.begin(), pts.end());
  double hv = 0.0, best = ref[1];
  for (const Point2& p : pts) {
    if (p[1] < best) {
      hv += (ref[0] - p[0]) * (best - p[1]);
      best = p[1];
    }
  }
  return hv;
}

}  // namespace

double Hypervolume2D(std::span<const Point2> points, const Point2& ref) {
  std::vector<Point2> pts;
  pts.reserve(points.size());
  for (const Point2& p : points)
    if (p[0] < ref[0] && p[1] < ref[1]) pts.push_back(p);
  return SweepArea(pts, ref);
}

double Hypervolume2D(const Eigen::MatrixXd& f, const Point2& ref) {
  if (f.rows() > 0 && f.cols() != 2)
    throw Error("Hypervolume2D: objectives have " + std::to_string(f.cols()) +
                " columns; pass an (n x 2) matrix");
  std::vector<Point2> pts;
  pts.reserve(static_cast<std::size_t>(f.rows()));
  for (Eigen::Index i = 0; i < f.rows(); ++i)
    if (f(i, 0) < ref[0] && f(i, 1) < ref[1]) pts.push_back({f(i, 0), f(i, 1)});
  return SweepArea(pts, ref);
}

std::vector<double> HypervolumeContributions2D(const Eigen::MatrixXd& f,
                                               std::span<const int> members, const Point2& ref) {
  GTOS_CHECK(f.cols() == 2, "HypervolumeContributions2D needs (n x 2) objectives");
  const std::size_t k = members.size();
  std::vector<std::size_t> order(k);
  std::iota(order.begin(), order.end(), std::size_t{0});
  // Mutually non-dominated: ascending f_1 means descending f_2; ties in f_1 are duplicates.
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const int ia = members[a], ib = members[b];
    if (f(ia, 0) != f(ib, 0)) return f(ia, 0) < f(ib, 0);
    return a < b;
  });
  std::vector<double> contrib(k, 0.0);
  for (std::size_t s = 0; s < k; ++s) {
    const int i = members[order[s]];
    const double next1 = std::min(s + 1 < k ? f(members[order[s + 1]], 0) : ref[0], ref[0]);
    const double prev2 = std::min(s > 0 ? f(members[order[s - 1]], 1) : ref[1], ref[1]);
    const double w = next1 - f(i, 0), h = prev2 - f(i, 1);
    double c = w * h;
    if (std::isnan(c)) c = 0.0;  // inf·0 or inf−inf: a duplicate at an infinite end
    contrib[order[s]] = (w <= 0.0 || h <= 0.0) ? 0.0 : c;
  }
  return contrib;
}

std::vector<int> NearOptimal(const Eigen::MatrixXd& v, std::span<const int> front, double d_near) {
  if (!(d_near >= 0.0)) throw Error("d_near = " + std::to_string(d_near) + ": must be >= 0");
  const double d2max = d_near * d_near;
  std::vector<int> out;
  for (Eigen::Index i = 0; i < v.rows(); ++i) {
    for (int q : front) {
      if ((v.row(i) - v.row(q)).squaredNorm() <= d2max) {
        out.push_back(static_cast<int>(i));
        break;
      }
    }
  }
  return out;
}

}  // namespace gtos::opt
