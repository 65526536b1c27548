#include "common/stats/ttest.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "common/core/error.h"

namespace gtos::stats {
namespace {

// Student's sleep data (docs/algorithms.md#the-paired-t-test; R t.test(extra ~ group, paired =
// TRUE), scipy ttest_rel): t = −4.062127683382037, df = 9, p = 0.00283289019738427.
TEST(PairedTTest, SleepData) {
  const std::vector<double> g1{0.7, -1.6, -0.2, -1.2, -0.1, 3.4, 3.7, 0.8, 0.0, 2.0};
  const std::vector<double> g2{1.9, 0.8, 1.1, 0.1, -0.1, 4.4, 5.5, 1.6, 4.6, 3.4};
  const PairedTTestResult r = PairedTTest(g1, g2);
  EXPECT_EQ(r.n, 10);
  EXPECT_EQ(r.df, 9.0);
  EXPECT_NEAR(r.mean_diff, -1.58, 1e-12);
  EXPECT_NEAR(r.sd_diff, 1.2299954832798732, 1e-12);
  EXPECT_NEAR(r.se, 0.3889587238883952, 1e-12);
  EXPECT_NEAR(r.t, -4.062127683382037, 1e-12);
  EXPECT_NEAR(r.p_two_sided, 0.00283289019738427, 1e-13);
  EXPECT_NEAR(r.p_less, 0.001416445098692135, 1e-13);
  EXPECT_NEAR(r.p_greater, 1.0 - 0.001416445098692135, 1e-13);
  EXPECT_NEAR(r.ci_low, -2.459885763254729, 1e-10);  // quantile: see QuantileInvertsTheCdf
  EXPECT_NEAR(r.ci_high, -0.7001142367452712, 1e-10);
  std::printf("sleep: t = %.15f, p = %.15g, CI = [%.12f, %.12f]\n", r.t, r.p_two_sided, r.ci_low,
              r.ci_high);
}

TEST(PairedTTest, ToyCase) {
  const std::vector<double> a{1, 2, 3, 4, 5}, b{2, 4, 5, 4, 7};
  const PairedTTestResult r = PairedTTest(a, b);
  EXPECT_NEAR(r.t, -3.5, 1e-12);
  EXPECT_NEAR(r.p_two_sided, 0.02489616346022276, 1e-13);
}

TEST(StudentT, TwoSidedPValuesMatchScipy) {
  struct Row {
    double t, df, p;
  };
  const Row rows[] = {
      {2.262157162740992, 9, 0.0500000000046756}, {1, 1, 0.5},
      {1, 2, 0.422649730810374},                  {2, 5, 0.101939478829858},
      {3, 30, 0.00538996406565194},               {0, 7, 1.0},
      {10, 100, 9.90168898459409e-17},            {12.706204736174703, 1, 0.05},
  };
  for (const Row& r : rows) {
    SCOPED_TRACE(r.t);
    EXPECT_NEAR(StudentTTwoSidedP(r.t, r.df), r.p, 1e-12 * std::max(r.p, 1e-3));
    EXPECT_NEAR(StudentTTwoSidedP(-r.t, r.df), r.p, 1e-12 * std::max(r.p, 1e-3));
  }
  // Closed forms: Cauchy (df 1) 1 − (2/π) atan|t|, df 2: 1 − |t|/√(2 + t²).
  for (double t : {0.1, 0.7, 3.0, 25.0}) {
    EXPECT_NEAR(StudentTTwoSidedP(t, 1), 1 - 2 / std::numbers::pi * std::atan(t), 1e-14);
    EXPECT_NEAR(StudentTTwoSidedP(t, 2), 1 - t / std::sqrt(2 + t * t), 1e-14);
  }
}

TEST(StudentT, QuantileInvertsTheCdf) {
  // scipy's own quantile and p-value differ here: p(2.262157162740992, 9) = 0.0500000000046756,
  // i.e. the exact root of p = 0.05 lies 5.8e-11 higher. Hence 1e-10.
  EXPECT_NEAR(StudentTQuantile(0.975, 9), 2.2621571627409915, 1e-10);
  EXPECT_NEAR(StudentTQuantile(0.975, 1), 12.706204736174703, 1e-9);
  EXPECT_NEAR(StudentTQuantile(0.025, 9), -2.2621571627409915, 1e-10);
  EXPECT_EQ(StudentTQuantile(0.5, 4), 0.0);
  for (double p : {0.001, 0.2, 0.6, 0.99})
    for (double df : {1.0, 3.0, 40.0}) EXPECT_NEAR(StudentTCdf(StudentTQuantile(p, df), df), p, 1e-13);
}

TEST(IncompleteBeta, ReferenceValuesAndIdentities) {
  EXPECT_NEAR(RegularizedIncompleteBeta(0.5, 0.5, 0.5), 0.5, 1e-15);
  EXPECT_NEAR(RegularizedIncompleteBeta(2, 3, 0.4), 0.5248, 1e-15);
  EXPECT_NEAR(RegularizedIncompleteBeta(10, 0.5, 0.3), 1.22052292795317e-06, 1e-18);
  EXPECT_NEAR(RegularizedIncompleteBeta(4.5, 0.5, 0.9), 0.343436396137913, 1e-14);
  EXPECT_NEAR(RegularizedIncompleteBeta(1, 1, 0.3), 0.3, 1e-15);
  EXPECT_NEAR(RegularizedIncompleteBeta(50, 0.5, 0.95), 0.0238727054969907, 1e-14);
  for (double x : {0.1, 0.5, 0.83}) {
    EXPECT_NEAR(RegularizedIncompleteBeta(1, 2.5, x), 1 - std::pow(1 - x, 2.5), 1e-14);
    EXPECT_NEAR(RegularizedIncompleteBeta(3.5, 1, x), std::pow(x, 3.5), 1e-14);
    EXPECT_NEAR(RegularizedIncompleteBeta(2.5, 4, x), 1 - RegularizedIncompleteBeta(4, 2.5, 1 - x), 1e-14);
  }
  EXPECT_THROW(RegularizedIncompleteBeta(0, 1, 0.5), Error);
  EXPECT_THROW(RegularizedIncompleteBeta(1, 1, 1.5), Error);
}

TEST(Descriptive, MeanSdAndConfidenceInterval) {
  const std::vector<double> d{-1.2, -2.4, -1.3, -1.3, 0.0, -1.0, -1.8, -0.8, -4.6, -1.4};  // sleep g1 − g2
  EXPECT_NEAR(Mean(d), -1.58, 1e-12);
  EXPECT_NEAR(SampleStdDev(d), 1.2299954832798732, 1e-12);
  const MeanInterval ci = MeanConfidenceInterval(d);
  EXPECT_NEAR(ci.low, -2.459885763254729, 1e-10);
  EXPECT_NEAR(ci.high, -0.7001142367452712, 1e-10);
  EXPECT_THROW(Mean(std::vector<double>{}), Error);
  EXPECT_THROW(SampleStdDev(std::vector<double>{1.0}), Error);
  EXPECT_THROW(MeanConfidenceInterval(d, 1.0), Error);
}

// Published values: binom.wilson (R package binom) and prop.test(correct = FALSE): 5 of 20 gives
// [0.1119, 0.4687]; 0 and 20 of 20 give [0, 0.1611] and [0.8389, 1]; z_0.975 = 1.959964.
TEST(WilsonInterval, PublishedValues) {
  EXPECT_NEAR(NormalQuantile(0.975), 1.959963984540054, 1e-12);
  EXPECT_NEAR(NormalQuantile(0.5), 0.0, 1e-15);
  const ProportionInterval a = WilsonInterval(5, 20);
  EXPECT_DOUBLE_EQ(a.p, 0.25);
  EXPECT_NEAR(a.low, 0.1118617014, 1e-9);
  EXPECT_NEAR(a.high, 0.4687008776, 1e-9);
  EXPECT_NEAR(WilsonInterval(0, 20).low, 0.0, 1e-15);
  EXPECT_NEAR(WilsonInterval(0, 20).high, 0.1611251581, 1e-9);
  EXPECT_NEAR(WilsonInterval(20, 20).low, 0.8388748419, 1e-9);
  EXPECT_DOUBLE_EQ(WilsonInterval(20, 20).high, 1.0);
  EXPECT_NEAR(WilsonInterval(159, 160).low, 0.9654510140, 1e-9);
  EXPECT_THROW(WilsonInterval(3, 2), Error);
  EXPECT_THROW(WilsonInterval(0, 0), Error);
  EXPECT_THROW(NormalQuantile(1.0), Error);
}

TEST(PairedTTest, DegenerateAndBadInputs) {
  const std::vector<double> a{1, 2, 3}, shifted{0, 1, 2}, b2{1, 2};
  const PairedTTestResult r = PairedTTest(a, shifted);  // every difference is exactly 1
  EXPECT_TRUE(std::isinf(r.t) && r.t > 0);
  EXPECT_EQ(r.p_two_sided, 0.0);
  EXPECT_EQ(r.p_greater, 1.0 - r.p_less);
  EXPECT_EQ(r.p_less, 1.0);
  const PairedTTestResult same = PairedTTest(a, a);
  EXPECT_TRUE(std::isnan(same.t));
  EXPECT_TRUE(std::isnan(same.p_two_sided));
  EXPECT_THROW(PairedTTest(a, b2), Error);
  EXPECT_THROW(PairedTTest(std::vector<double>{1.0}, std::vector<double>{2.0}), Error);
  const std::vector<double> bad{1, NAN, 3};
  EXPECT_THROW(PairedTTest(a, bad), Error);
}

}  // namespace
}  // namespace gtos::stats
