#include "common/stats/ttest.h"

#include <Eigen/Core>
#include <unsupported/Eigen/SpecialFunctions>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "common/core/error.h"

namespace gtos::stats {

double Mean(std::span<const double> x) {
  if (x.empty()) throw Error("mean: no samples");
  double s = 0.0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

double SampleStdDev(std::span<const double> x) {
  if (x.size() < 2) throw Error("standard deviation: needs at least 2 samples, got " + std::to_string(x.size()));
  const double m = Mean(x);
  double ss = 0.0;
  for (double v : x) ss += (v - m) * (v - m);
  return std::sqrt(ss / static_cast<double>(x.size() - 1));
}

double RegularizedIncompleteBeta(double a, double b, double x) {
  if (!(a > 0.0) || !(b > 0.0) || !(x >= 0.0 && x <= 1.0))
    throw Error("incomplete beta: need a, b > 0 and x in [0, 1], got a = " + std::to_string(a) +
                ", b = " + std::to_string(b) + ", x = " + std::to_string(x));
  Eigen::Array<double, 1, 1> aa, bb, xx;
  aa(0) = a;
  bb(0) = b;
  xx(0) = x;
  const Eigen::Array<double, 1, 1> r = Eigen::betainc(aa, bb, xx);
  return r(0);
}

namespace {

void CheckDf(double df) {
  if (!(df > 0.0) || !std::isfinite(df))
    throw Error("student t: df = " + std::to_string(df) + ", must be finite and > 0");
}

}  // namespace

double StudentTTwoSidedP(double t, double df) {
  CheckDf(df);
  if (std::isnan(t)) return std::numeric_limits<double>::quiet_NaN();
  if (std::isinf(t)) return 0.0;
  return RegularizedIncompleteBeta(df / 2.0, 0.5, df / (df + t * t));
}

double StudentTCdf(double t, double df) {
  const double tail = 0.5 * StudentTTwoSidedP(t, df);  // P(T ≥ |t|)
  return t >= 0.0 ? 1.0 - tail : tail;
}

double StudentTQuantile(double p, double df) {
  CheckDf(df);
  if (!(p > 0.0 && p < 1.0))
    throw Error("student t quantile: p = " + std::to_string(p) + ", must be in (0, 1)");
  if (p == 0.5) return 0.0;
  // Work in the upper tail (symmetry) and bisect on P(T ≥ t) = q, which is decreasing in t.
  const double q = p > 0.5 ? 1.0 - p : p;
  double lo = 0.0, hi = 1.0;
  while (0.5 * StudentTTwoSidedP(hi, df) > q) {
    lo = hi;
    hi *= 2.0;
    if (hi > 1e300) break;
  }
  for (int it = 0; it < 2000; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;  // adjacent doubles
    (0.5 * StudentTTwoSidedP(mid, df) > q ? lo : hi) = mid;
  }
  const double t = 0.5 * (lo + hi);
  return p > 0.5 ? t : -t;
}

namespace {

void CheckConfidence(double c) {
  if (!(c > 0.0 && c < 1.0))
    throw Error("confidence = " + std::to_string(c) + ": must be in (0, 1), e.g. 0.95");
}

}  // namespace

MeanInterval MeanConfidenceInterval(std::span<const double> x, double confidence) {
  CheckConfidence(confidence);
  MeanInterval r;
  r.n = static_cast<int>(x.size());
  r.mean = Mean(x);
  r.sd = SampleStdDev(x);
  r.se = r.sd / std::sqrt(static_cast<double>(r.n));
  const double tq = StudentTQuantile(0.5 + confidence / 2.0, r.n - 1.0);
  r.low = r.mean - tq * r.se;
  r.high = r.mean + tq * r.se;
  r.confidence = confidence;
  return r;
}

double NormalQuantile(double p) {
  if (!(p > 0.0 && p < 1.0)) throw Error("normal quantile: p must be in (0, 1), got " + std::to_string(p));
  double lo = -40.0, hi = 40.0;  // Phi(x) = erfc(-x / sqrt 2) / 2, increasing
  for (int i = 0; i < 200 && hi - lo > 0.0; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid == lo || mid == hi) break;
    if (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

ProportionInterval WilsonInterval(int successes, int n, double confidence) {
  CheckConfidence(confidence);
  if (n < 1 || successes < 0 || successes > n) {
    throw Error("Wilson interval: need 0 <= successes <= n and n >= 1, got " + std::to_string(successes) + " of " +
                std::to_string(n));
  }
  ProportionInterval r;
  r.successes = successes;
  r.n = n;
  r.confidence = confidence;
  r.p = static_cast<double>(successes) / n;
  const double z = NormalQuantile(0.5 + confidence / 2.0), z2 = z * z, nn = static_cast<double>(n);
  const double d = 1.0 + z2 / nn;
  const double centre = (r.p + z2 / (2.0 * nn)) / d;
  const double half = z * std::sqrt(r.p * (1.0 - r.p) / nn + z2 / (4.0 * nn * nn)) / d;
  r.low = std::max(0.0, centre - half);
  r.high = std::min(1.0, centre + half);
  return r;
}

PairedTTestResult PairedTTest(std::span<const double> a, std::span<const double> b,
                              double confidence) {
  CheckConfidence(confidence);
  if (a.size() != b.size())
    throw Error("paired t-test: samples have " + std::to_string(a.size()) + " and " +
                std::to_string(b.size()) + " values; pair every a with one b");
  if (a.size() < 2) throw Error("paired t-test: needs at least 2 pairs, got " + std::to_string(a.size()));
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a[i]) || !std::isfinite(b[i]))
      throw Error("paired t-test: pair " + std::to_string(i) + " is not finite");
    d[i] = a[i] - b[i];
  }
  PairedTTestResult r;
  r.confidence = confidence;
  r.n = static_cast<int>(d.size());
  r.df = r.n - 1.0;
  r.mean_diff = Mean(d);
  r.sd_diff = SampleStdDev(d);
  r.se = r.sd_diff / std::sqrt(static_cast<double>(r.n));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (r.se == 0.0) {
    if (r.mean_diff == 0.0) {
      r.t = r.p_two_sided = r.p_less = r.p_greater = nan;
    } else {
      r.t = r.mean_diff > 0 ? std::numeric_limits<double>::infinity()
                            : -std::numeric_limits<double>::infinity();
      r.p_two_sided = 0.0;
      r.p_less = r.mean_diff < 0 ? 0.0 : 1.0;
      r.p_greater = 1.0 - r.p_less;
    }
    r.ci_low = r.ci_high = r.mean_diff;
    return r;
  }
  r.t = r.mean_diff / r.se;
  r.p_two_sided = StudentTTwoSidedP(r.t, r.df);
  r.p_less = r.t < 0 ? r.p_two_sided / 2.0 : 1.0 - r.p_two_sided / 2.0;
  r.p_greater = 1.0 - r.p_less;
  const double tq = StudentTQuantile(0.5 + confidence / 2.0, r.df);
  r.ci_low = r.mean_diff - tq * r.se;
  r.ci_high = r.mean_diff + tq * r.se;
  return r;
}

}  // namespace gtos::stats
