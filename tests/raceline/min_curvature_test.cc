// Minimum-curvature QP and IQP against known answers: the annulus (the largest radius has the
// least curvature), invariance under rigid motions, infeasible corridors, a dense cross-check of
// the lifted sparse QP, and bad input.
// GCC 12 with -march=native (AVX-512) reports -Wmaybe-uninitialized inside Eigen's dense
// kernels (a false positive in the intrinsics headers); silenced for this file only.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "common/core/error.h"
#include "common/raceline/closed_spline.h"
#include "common/raceline/min_curvature.h"
#include "tests/support/synthetic_track.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

MinCurvatureQpInput Circle(double r, int n, bool ccw, double w) {
  MinCurvatureQpInput in;
  for (int i = 0; i < n; ++i) {
    const double t = (ccw ? 1.0 : -1.0) * 2.0 * M_PI * i / n;
    in.x.push_back(r * std::cos(t));
    in.y.push_back(r * std::sin(t));
  }
  in.lo.assign(n, -w);
  in.hi.assign(n, w);
  return in;
}

MinCurvatureQpInput Lobed(int n) {
  MinCurvatureQpInput in;
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * M_PI * i / n;
    const double r = 12.0 * (1.0 + 0.2 * std::sin(3.0 * t));
    in.x.push_back(1.3 * r * std::cos(t));
    in.y.push_back(r * std::sin(t));
    in.lo.push_back(-0.4 - 0.2 * std::sin(i));
    in.hi.push_back(0.5 + 0.1 * std::cos(3.0 * i));
  }
  return in;
}

TEST(MinCurvatureQpTest, CircleIsPushedToTheOuterBoundEverywhere) {
  // Counter-clockwise: the outside is to the right, i.e. alpha = -w (alpha is along the left
  // normal); clockwise: +w. kappa = 1 / (R + w) is the least curvature a closed loop in the
  // annulus can have.
  for (bool ccw : {true, false}) {
    const double w = 0.8;
    const MinCurvatureQpOutput out = SolveMinCurvatureQp(Circle(10.0, 120, ccw, w));
    ASSERT_EQ(out.qp.status, QpStatus::kSolved) << out.qp.message;
    for (double a : out.alpha) EXPECT_NEAR(a, ccw ? -w : w, 1e-6);
    EXPECT_LT(out.qp.primal_residual, 1e-6);
    EXPECT_LT(out.qp.dual_residual, 1e-6);
    // The shifted circle's curvature is 1 / 10.8, up to the interpolating spline's own error on
    // a 120-gon (2.3e-4 relative); the linearisation error is second order, (w/R)^2 / R.
    for (double k : out.kappa_true) EXPECT_NEAR(std::fabs(k), 1.0 / 10.8, 3e-5);
    EXPECT_LT(out.curvature_error, 1e-3);
  }
}

TEST(MinCurvatureQpTest, RotationAndTranslationLeaveAlphaUnchanged) {
  const MinCurvatureQpInput a = Lobed(150);
  MinCurvatureQpInput b = a;
  const double th = 0.7, c = std::cos(th), s = std::sin(th);
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    b.x[i] = c * a.x[i] - s * a.y[i] + 123.4;
    b.y[i] = s * a.x[i] + c * a.y[i] - 56.7;
  }
  const MinCurvatureQpOutput oa = SolveMinCurvatureQp(a), ob = SolveMinCurvatureQp(b);
  ASSERT_EQ(oa.qp.status, QpStatus::kSolved);
  ASSERT_EQ(ob.qp.status, QpStatus::kSolved);
  int at_bound = 0;
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    EXPECT_NEAR(oa.alpha[i], ob.alpha[i], 1e-7) << i;
    at_bound += std::fabs(oa.alpha[i] - a.lo[i]) < 1e-7 || std::fabs(oa.alpha[i] - a.hi[i]) < 1e-7;
  }
  EXPECT_GT(at_bound, 0);  // the case has active bounds
}

TEST(MinCurvatureQpTest, ZeroWidthCorridorIsReportedInfeasible) {
  // TUM's bounds with zero track width: -(0 - w_veh/2) <= alpha <= 0 - w_veh/2, an empty interval.
  MinCurvatureQpInput in = Circle(10.0, 60, true, 0.0);
  for (std::size_t i = 0; i < in.x.size(); ++i) {
    in.lo[i] = 0.155;
    in.hi[i] = -0.155;
  }
  const MinCurvatureQpOutput out = SolveMinCurvatureQp(in);
  EXPECT_EQ(out.qp.status, QpStatus::kPrimalInfeasible);
}

TEST(MinCurvatureQpTest, SmallCaseMatchesADenseSolveOfTheSameProblem) {
  // Dense oracle, built independently of the lifted formulation: the curvature Jacobian by
  // central differences of the true spline curvature, then the box-constrained least squares
  // min |k0 + G a|^2, lo <= a <= hi, solved by enumerating active sets with dense LU.
  const int n = 9;
  MinCurvatureQpInput in;
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * M_PI * i / n;
    in.x.push_back(6.0 * std::cos(t));
    in.y.push_back(4.0 * std::sin(t));
    in.lo.push_back(-0.3);
    in.hi.push_back(0.25);
  }
  const MinCurvatureQpOutput out = SolveMinCurvatureQp(in);
  ASSERT_EQ(out.qp.status, QpStatus::kSolved) << out.qp.message;
  EXPECT_LT(out.qp.primal_residual, 1e-6);
  EXPECT_LT(out.qp.dual_residual, 1e-6);
  EXPECT_LT(out.qp.complementarity, 1e-6);

  auto kappa = [&](const Eigen::VectorXd& a) {
    std::vector<double> x(n), y(n);
    for (int i = 0; i < n; ++i) {
      x[i] = in.x[i] + a[i] * out.nx[i];
      y[i] = in.y[i] + a[i] * out.ny[i];
    }
    const ClosedCubicSpline sp(x, y);
    Eigen::VectorXd k(n);
    for (int i = 0; i < n; ++i) k[i] = sp.KnotCurvature(i);
    return k;
  };
  const Eigen::VectorXd k0 = kappa(Eigen::VectorXd::Zero(n));
  Eigen::MatrixXd G(n, n);
  const double eps = 1e-5;
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
    e[j] = eps;
    G.col(j) = (kappa(e) - kappa(-e)) / (2.0 * eps);
  }
  const Eigen::MatrixXd P = 2.0 * G.transpose() * G;
  const Eigen::VectorXd q = 2.0 * G.transpose() * k0;
  int combos = 1;
  for (int i = 0; i < n; ++i) combos *= 3;
  int found = 0;
  Eigen::VectorXd best;
  for (int c = 0; c < combos; ++c) {
    std::vector<int> st(n);
    int v = c;
    for (int i = 0; i < n; ++i) { st[i] = v % 3; v /= 3; }
    std::vector<int> fr;
    Eigen::VectorXd a = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < n; ++i) {
      if (st[i] == 1) a[i] = in.lo[i];
      else if (st[i] == 2) a[i] = in.hi[i];
      else fr.push_back(i);
    }
    const int nf = static_cast<int>(fr.size());
    if (nf > 0) {
      Eigen::MatrixXd Pf(nf, nf);
      Eigen::VectorXd rhs(nf);
      for (int r = 0; r < nf; ++r) {
        rhs[r] = -q[fr[r]] - P.row(fr[r]).dot(a);
        for (int s = 0; s < nf; ++s) Pf(r, s) = P(fr[r], fr[s]);
      }
      const Eigen::VectorXd af = Pf.fullPivLu().solve(rhs);
      for (int r = 0; r < nf; ++r) a[fr[r]] = af[r];
    }
    const Eigen::VectorXd g = P * a + q;
    bool ok = true;
    for (int i = 0; i < n && ok; ++i) {
      if (st[i] == 0) ok = a[i] >= in.lo[i] - 1e-12 && a[i] <= in.hi[i] + 1e-12;
      if (st[i] == 1) ok = g[i] >= -1e-9;   // at the lower bound the gradient points up
      if (st[i] == 2) ok = g[i] <= 1e-9;
    }
    if (ok) { ++found; best = a; }
  }
  ASSERT_EQ(found, 1);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(out.alpha[i], best[i], 1e-6) << i;
}

// A circular annulus: centreline radius 10 m, walls 1.1 m either side.
testing::SyntheticTrackSpec AnnulusSpec(const char* name) {
  testing::SyntheticTrackSpec spec;
  spec.name = name;
  spec.radius = 10.0;
  spec.wobble = 0.0;
  spec.aspect = 1.0;
  spec.with_raceline = false;
  return spec;
}

TEST(MinCurvatureTrackTest, AnnulusLineRunsAlongTheOuterWallAtTheMargin) {
  const testing::SyntheticTrackSpec spec = AnnulusSpec("Annulus");
  const TrackModel track = TrackModel::Load(testing::WriteSyntheticTrack(testing::MakeTempDir("annulus"), spec));
  MinCurvatureOptions o;
  o.length_weight = 0.0;  // the pure minimum-curvature line (a length term pulls a circle inwards)
  const VehicleParams p;
  const MinCurvatureResult r = OptimizeMinCurvature(track, p, o, VelocityProfileOptions{8.0, 1.0});
  EXPECT_TRUE(r.converged);
  const double c = 0.5 * p.width + o.safety_margin;
  // The centre of the synthetic circle: its first point (R, 0) is moved to (0, 0).
  const double cx = -spec.radius, cy = 0.0;
  double rmin = 1e9, rmax = -1e9, dmin = 1e9, dmax = 0.0;
  for (int i = 0; i < r.line.line.size(); ++i) {
    const double x = r.line.line.x()[i], y = r.line.line.y()[i];
    const double rad = std::hypot(x - cx, y - cy);
    rmin = std::min(rmin, rad);
    rmax = std::max(rmax, rad);
    double wx, wy;
    const double d = ExactWallDistance(track.map(), x, y, &wx, &wy);
    dmin = std::min(dmin, d);
    dmax = std::max(dmax, d);
    EXPECT_GT(std::hypot(wx - cx, wy - cy), rad) << "nearest wall not the outer one at " << i;
  }
  // At the outer bound: the closest approach is the clearance (plus the knots' 0.01 m slack);
  // elsewhere the drawn wall's pixels wander by a few centimetres from the circle.
  EXPECT_GE(dmin, c - 1e-3);
  EXPECT_LE(dmin, c + 0.02);
  EXPECT_LE(dmax, c + 0.07);
  // A circle (least curvature: the largest radius the corridor allows), outside the centreline
  // radius by the half width less the drawn wall's inner reach (<= 3 px with anti-aliasing) and the
  // clearance.
  EXPECT_GT(rmin, spec.radius + 1.1 - 3.0 * spec.resolution - c - 0.02);
  EXPECT_LT(rmax, spec.radius + 1.1 - c);
  EXPECT_LT(rmax - rmin, 0.03);
}

TEST(MinCurvatureTrackTest, LengthTermSettlesTheAnnulusLineOnItsKnownRadius) {
  // With the length term, a circle of radius R costs 2π (1/R + w R): least at R = 1/√w. Inside
  // the annulus the line is that circle.
  const testing::SyntheticTrackSpec spec = AnnulusSpec("AnnulusW");
  const TrackModel track = TrackModel::Load(testing::WriteSyntheticTrack(testing::MakeTempDir("annulus_w"), spec));
  for (double target : {9.6, 10.4}) {
    MinCurvatureOptions o;
    o.length_weight = 1.0 / (target * target);
    const MinCurvatureResult r = OptimizeMinCurvature(track, VehicleParams{}, o, {8.0, 1.0});
    EXPECT_TRUE(r.converged);
    EXPECT_DOUBLE_EQ(r.length_weight, o.length_weight);
    double rmin = 1e9, rmax = -1e9;
    for (int i = 0; i < r.line.line.size(); ++i) {
      const double rad = std::hypot(r.line.line.x()[i] + spec.radius, r.line.line.y()[i]);
      rmin = std::min(rmin, rad);
      rmax = std::max(rmax, rad);
    }
    // The spline's own radius error on 0.4 m knots and the objective's flatness near its minimum
    // (a 1 % change of R changes the cost by 1e-4 relative) leave a few centimetres.
    EXPECT_NEAR(rmin, target, 0.05) << target;
    EXPECT_NEAR(rmax, target, 0.05) << target;
  }
}

TEST(MinCurvatureTrackTest, TranslatingTheTrackTranslatesTheLine) {
  const auto dir = testing::MakeTempDir("translate");
  testing::SyntheticTrackSpec a;
  a.name = "Here";
  a.with_raceline = false;
  testing::SyntheticTrackSpec b = a;
  b.name = "There";
  b.offset_x = 40 * a.resolution;
  b.offset_y = -24 * a.resolution;
  const TrackModel ta = TrackModel::Load(testing::WriteSyntheticTrack(dir, a));
  const TrackModel tb = TrackModel::Load(testing::WriteSyntheticTrack(dir, b));
  const MinCurvatureOptions o;
  const VehicleParams p;
  const MinCurvatureResult ra = OptimizeMinCurvature(ta, p, o, {});
  const MinCurvatureResult rb = OptimizeMinCurvature(tb, p, o, {});
  ASSERT_EQ(ra.line.line.size(), rb.line.line.size());
  ASSERT_EQ(ra.iterations.size(), rb.iterations.size());
  for (int i = 0; i < ra.line.line.size(); ++i) {
    EXPECT_NEAR(ra.line.line.x()[i] + b.offset_x, rb.line.line.x()[i], 1e-6);
    EXPECT_NEAR(ra.line.line.y()[i] + b.offset_y, rb.line.line.y()[i], 1e-6);
  }
}

TEST(MinCurvatureTrackTest, CurvatureLimitIsKeptOrReportedUnreachable) {
  // A limit below the unconstrained line's largest curvature but reachable in the corridor is
  // kept (the elastic limit lets the trust-region steps from the sharper centreline stay
  // feasible); one no line can keep is a one-line error.
  const auto dir = testing::MakeTempDir("kappa_limit");
  testing::SyntheticTrackSpec spec;
  spec.name = "Lobes";
  spec.with_raceline = false;
  const TrackModel track = TrackModel::Load(testing::WriteSyntheticTrack(dir, spec));
  const VehicleParams p;
  MinCurvatureOptions o;
  o.length_weight = 0.0;  // objective = Σκ², so that the limit can only raise it
  const MinCurvatureResult free_line = OptimizeMinCurvature(track, p, o, {8.0, 1.0});
  const LineMetrics free_m = EvaluateLine(free_line.line.line, track, p, {8.0, 1.0});
  o.curvature_limit = 0.9 * free_m.max_abs_curvature;
  const MinCurvatureResult r = OptimizeMinCurvature(track, p, o, {8.0, 1.0});
  EXPECT_TRUE(r.converged);
  const LineMetrics m = EvaluateLine(r.line.line, track, p, {8.0, 1.0});
  EXPECT_LE(m.max_abs_curvature, o.curvature_limit + o.curvature_error_allowed);
  EXPECT_GE(m.sum_curvature_sq, free_m.sum_curvature_sq - 1e-3);  // a constraint costs
  o.curvature_limit = 0.02;  // a 50 m radius on a loop of radius ~14 m
  try {
    OptimizeMinCurvature(track, p, o, {8.0, 1.0});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("curvature-limit"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

TEST(MinCurvatureTrackTest, CorridorNarrowerThanTheCarIsReportedInfeasible) {
  const auto dir = testing::MakeTempDir("narrow");
  testing::SyntheticTrackSpec spec;
  spec.name = "Narrow";
  spec.half_width = 0.2;  // walls 0.2 m from the centreline: no room for 0.155 m + margin
  spec.with_raceline = false;
  const TrackModel track = TrackModel::Load(testing::WriteSyntheticTrack(dir, spec));
  try {
    OptimizeMinCurvature(track, VehicleParams{}, MinCurvatureOptions{}, {});
    FAIL() << "expected an infeasibility error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("infeasible"), std::string::npos) << m;
    EXPECT_NE(m.find("too narrow"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

class BadInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto dir = testing::MakeTempDir("badrl");
    testing::SyntheticTrackSpec spec;
    spec.name = "Good";
    track_ = std::make_unique<TrackModel>(TrackModel::Load(testing::WriteSyntheticTrack(dir, spec)));
  }
  std::string ErrorOf(const Centerline& c) {
    try {
      const TrackModel t = TrackModel::FromParts("Bad", track_->map(), c, std::nullopt);
      OptimizeMinCurvature(t, VehicleParams{}, MinCurvatureOptions{}, {});
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  std::unique_ptr<TrackModel> track_;
};

TEST_F(BadInputTest, OpenCenterlineIsAClearError) {
  const Centerline& g = track_->centerline();
  Centerline c;
  const int n = g.line.size() / 2;  // half the loop
  std::vector<double> x(g.line.x().begin(), g.line.x().begin() + n);
  std::vector<double> y(g.line.y().begin(), g.line.y().begin() + n);
  c.line = ClosedPolyline(x, y);
  c.w_right.assign(n, 1.1);
  c.w_left.assign(n, 1.1);
  const std::string m = ErrorOf(c);
  EXPECT_NE(m.find("open"), std::string::npos) << m;
}

TEST_F(BadInputTest, NanWidthIsAClearError) {
  Centerline c = track_->centerline();
  c.w_left[5] = std::numeric_limits<double>::quiet_NaN();
  const std::string m = ErrorOf(c);
  EXPECT_NE(m.find("width of centerline point 5"), std::string::npos) << m;
}

TEST_F(BadInputTest, TooFewPointsIsAClearError) {
  const Centerline& g = track_->centerline();
  Centerline c;
  std::vector<double> x, y;
  const int n = g.line.size();
  for (int k = 0; k < 6; ++k) {  // 6 points spread around the loop (still closed)
    x.push_back(g.line.x()[k * n / 6]);
    y.push_back(g.line.y()[k * n / 6]);
  }
  c.line = ClosedPolyline(x, y);
  c.w_right.assign(6, 1.1);
  c.w_left.assign(6, 1.1);
  const std::string m = ErrorOf(c);
  EXPECT_NE(m.find("at least 10"), std::string::npos) << m;
}

}  // namespace
}  // namespace gtos
