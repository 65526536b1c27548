// Descriptive statistics, the Student-t distribution and the paired t-test
// (docs/algorithms.md#the-paired-t-test),
// for the head-to-head experiments (docs/method.md#the-experiments: paired t-test of GT vs non-GT
// win rates).
// The t distribution goes through the regularized incomplete beta function (Eigen::betainc,
// Cephes incbet): two-sided p = I_{df/(df+t²)}(df/2, 1/2).
#pragma once

#include <span>

namespace gtos::stats {

double Mean(std::span<const double> x);          // throws gtos::Error when empty
double SampleStdDev(std::span<const double> x);  // n − 1 denominator; throws when n < 2

// I_x(a, b), a, b > 0, x ∈ [0, 1].
double RegularizedIncompleteBeta(double a, double b, double x);
// Student t with df > 0 degrees of freedom: CDF, two-sided p-value P(|T| ≥ |t|), and the
// quantile (inverse CDF) for p ∈ (0, 1), found by bisection to double precision.
double StudentTCdf(double t, double df);
double StudentTTwoSidedP(double t, double df);
double StudentTQuantile(double p, double df);

struct MeanInterval {
  int n = 0;
  double mean = 0, sd = 0, se = 0;  // se = sd/√n
  double low = 0, high = 0;         // mean ∓ t_{1−α/2, n−1} · se
  double confidence = 0.95;
};
// Student-t confidence interval of the mean; needs n >= 2 and confidence ∈ (0, 1).
MeanInterval MeanConfidenceInterval(std::span<const double> x, double confidence = 0.95);

struct PairedTTestResult {
  int n = 0;
  double df = 0;
  double mean_diff = 0;  // mean of d = a − b
  double sd_diff = 0;    // sample sd of d
  double se = 0;         // sd_diff / √n
  double t = 0;          // mean_diff / se
  double p_two_sided = 0;
  double p_less = 0;     // H1: mean(a − b) < 0
  double p_greater = 0;  // H1: mean(a − b) > 0
  double ci_low = 0, ci_high = 0;  // confidence interval of mean_diff
  double confidence = 0.95;
};

// The standard normal quantile (inverse CDF) for p ∈ (0, 1), by bisection to double precision.
double NormalQuantile(double p);

// The Wilson score interval of a binomial proportion (no continuity correction, as R's
// prop.test(correct = FALSE) and binom.wilson): successes of n trials, 0 <= successes <= n, n >= 1.
struct ProportionInterval {
  int successes = 0, n = 0;
  double p = 0, low = 0, high = 0;
  double confidence = 0.95;
};
ProportionInterval WilsonInterval(int successes, int n, double confidence = 0.95);

// Paired t-test of a against b (same length n >= 2). Degenerate case sd_diff = 0: t = ±inf with
// p_two_sided = 0 when mean_diff ≠ 0, and t = p = NaN when every difference is 0 (as scipy).
// Throws gtos::Error for different lengths, n < 2, non-finite input or a bad confidence.
PairedTTestResult PairedTTest(std::span<const double> a, std::span<const double> b,
                              double confidence = 0.95);

}  // namespace gtos::stats
