#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>
#include <fstream>

#include "common/core/angles.h"
#include "common/core/random.h"
#include "common/core/sincos.h"
#include "common/planner/spiral.h"
#include "common/planner/race_setup.h"
#include "common/planner/spiral_lut.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

// The spirals' batch sin/cos: within 3 ulp of libm's (measured: 2, in ulps of libm's value)
// over the headings spirals reach and well beyond, exact at 0, odd/even symmetric, and an element
// gets the same bits alone as in a batch (no dependence on the vector width).
TEST(SpiralTest, BatchSinCosMatchesLibmToAFewUlp) {
  Rng rng(5);
  constexpr int N = 4096;
  std::vector<double> x(N), s(N), c(N), s1(1), c1(1);
  double worst = 0.0;
  for (int rep = 0; rep < 64; ++rep) {
    const double span = rep < 32 ? 4.0 : (rep < 56 ? 100.0 : 1e5);
    for (double& v : x) v = rng.Uniform(-span, span);
    if (rep == 0) {
      x[0] = 0.0;
      x[1] = kPi / 4;
      x[2] = kPi / 2;
      x[3] = -kPi;
      x[4] = 1e-300;
    }
    SinCosBatch(x.data(), s.data(), c.data(), N);
    for (int i = 0; i < N; ++i) {
      const double es = std::sin(x[i]), ec = std::cos(x[i]);
      // Errors in ulps of the larger of |value| and 2^-30 (sin near its zeros has a tiny ulp;
      // an absolute 2^-80 there is far below anything a spiral integral sees).
      auto ulps = [](double got, double want) {
        const double u = std::nextafter(std::max(std::fabs(want), 0x1.0p-30), 1e300) - std::max(std::fabs(want), 0x1.0p-30);
        return std::fabs(got - want) / u;
      };
      worst = std::max({worst, ulps(s[i], es), ulps(c[i], ec)});
      ASSERT_LE(ulps(s[i], es), 3.0) << x[i];
      ASSERT_LE(ulps(c[i], ec), 3.0) << x[i];
      if (i % 97 == 0) {
        SinCosBatch(&x[i], s1.data(), c1.data(), 1);
        ASSERT_EQ(s1[0], s[i]);
        ASSERT_EQ(c1[0], c[i]);
        const double mx = -x[i];
        double ms, mc;
        SinCosBatch(&mx, &ms, &mc, 1);
        EXPECT_EQ(ms, -s[i]);
        EXPECT_EQ(mc, c[i]);
      }
    }
  }
  RecordProperty("worst_ulp", std::to_string(worst));
  double z = 0.0, sz, cz;
  SinCosBatch(&z, &sz, &cz, 1);
  EXPECT_EQ(sz, 0.0);
  EXPECT_EQ(cz, 1.0);
}

TEST(SpiralTest, StraightLineAndCircleAreExact) {
  // Zero curvature: a straight segment of length S.
  Spiral line{0, 0, 0, 0, 2.5};
  Pose2 e = SpiralEndPose(line);
  EXPECT_NEAR(e.x, 2.5, 1e-12);
  EXPECT_NEAR(e.y, 0.0, 1e-12);
  // Constant curvature k: a circular arc, end (sin(kS)/k, (1 - cos(kS))/k).
  const double k = 0.8, S = 1.7;
  Spiral arc{k, k, k, k, S};
  e = SpiralEndPose(arc, 400);  // Simpson: error ~ h^4, 1e-12 here (7e-8 at the default 24)
  EXPECT_NEAR(e.x, std::sin(k * S) / k, 1e-9);
  EXPECT_NEAR(e.y, (1 - std::cos(k * S)) / k, 1e-9);
  EXPECT_NEAR(e.theta, k * S, 1e-12);
  // The cubic passes through p0..p3 at thirds.
  Spiral c{0.1, -0.3, 0.5, 0.2, 3.0};
  EXPECT_NEAR(SpiralCurvature(c, 0.0), 0.1, 1e-12);
  EXPECT_NEAR(SpiralCurvature(c, 1.0), -0.3, 1e-12);
  EXPECT_NEAR(SpiralCurvature(c, 2.0), 0.5, 1e-12);
  EXPECT_NEAR(SpiralCurvature(c, 3.0), 0.2, 1e-12);
  // Sampling ends where integration ends.
  std::array<SpiralPoint, 20> pts;
  SampleSpiral(c, pts);
  const Pose2 ce = SpiralEndPose(c, 200);
  EXPECT_NEAR(pts.back().x, ce.x, 1e-5);
  EXPECT_NEAR(pts.back().y, ce.y, 1e-5);
  EXPECT_NEAR(pts.back().s, 3.0, 1e-12);
}

// Goals like the planner's: 1-4 m ahead, up to +-2 m aside, heading within +-0.6 rad, start
// curvature within +-0.6.
TEST(SpiralTest, NewtonReachesEveryGoalOfAReachableGrid) {
  int solved = 0, total = 0;
  for (double x = 1.0; x <= 4.0; x += 0.5) {
    for (double y = -2.0; y <= 2.0; y += 0.5) {
      for (double th = -0.4; th <= 0.41; th += 0.2) {
        for (double k0 : {-0.3, 0.0, 0.3}) {
          // Reachable within the car's curvature limit: moderate lateral offsets for the distance.
          if (std::fabs(y) > 0.4 * x) continue;
          ++total;
          const Pose2 goal{x, y, th};
          SpiralSolveOptions unlimited;
          unlimited.max_curvature = 1e9;
          const SpiralSolveResult r = SolveSpiral(goal, SpiralInitialGuess(goal, k0), unlimited);
          if (r.status != SpiralStatus::kOk) continue;
          ++solved;
          // With the car's curvature limit the same spiral is kept exactly when it respects it.
          double kmax = 0.0;
          for (int i = 0; i <= 100; ++i) kmax = std::max(kmax, std::fabs(SpiralCurvature(r.spiral, r.spiral.s * i / 100)));
          const SpiralSolveResult limited = SolveSpiral(goal, SpiralInitialGuess(goal, k0));
          EXPECT_EQ(limited.status == SpiralStatus::kOk, kmax <= SpiralSolveOptions{}.max_curvature + 1e-3)
              << x << " " << y << " " << th << " " << k0 << " kmax " << kmax;
          const Pose2 e = SpiralEndPose(r.spiral, 200);  // finer than the solver's own integration
          EXPECT_LE(std::hypot(e.x - x, e.y - y), 0.01) << x << " " << y << " " << th << " " << k0;
          EXPECT_LE(std::fabs(WrapToPi(e.theta - th)), 0.01);
          EXPECT_NEAR(r.spiral.p0, k0, 1e-12);
          EXPECT_EQ(r.spiral.p3, 0.0);
        }
      }
    }
  }
  EXPECT_EQ(solved, total);
}

// The reference solver: Newton's method on (p1, p2, S) one goal at a time, written plainly on the
// public SpiralEndPose (12 intervals) and SpiralCurvature: forward differences 1e-7 max(1, |v|),
// Cramer's rule, a step halved up to 12 times until the squared residual decreases.
SpiralSolveResult ReferenceSolve(const Pose2& goal, const Spiral& init, const SpiralSolveOptions& o = {}) {
  auto residual = [&](const Spiral& sp, double r[3]) {
    const Pose2 e = SpiralEndPose(sp, 12);
    r[0] = e.x - goal.x;
    r[1] = e.y - goal.y;
    r[2] = e.theta - goal.theta;
  };
  auto det3 = [](const double M[3][3]) {
    return M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
           M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
  };
  SpiralSolveResult res;
  Spiral sp = init;
  sp.p3 = 0.0;
  double r[3];
  residual(sp, r);
  double f = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
  for (int it = 0; it < o.max_iterations; ++it) {
    res.iterations = it;
    if (r[0] * r[0] + r[1] * r[1] <= o.pos_tol * o.pos_tol && std::fabs(r[2]) <= o.heading_tol) break;
    double J[3][3];
    for (int k = 0; k < 3; ++k) {
      Spiral q = sp;
      double* v = k == 0 ? &q.p1 : (k == 1 ? &q.p2 : &q.s);
      const double h = 1e-7 * std::max(1.0, std::fabs(*v));
      *v += h;
      double rk[3];
      residual(q, rk);
      for (int i = 0; i < 3; ++i) J[i][k] = (rk[i] - r[i]) / h;
    }
    const double det = det3(J);
    if (!(std::fabs(det) > 1e-14)) break;
    double dx[3];
    for (int k = 0; k < 3; ++k) {
      double M[3][3];
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) M[i][j] = j == k ? r[i] : J[i][j];
      }
      dx[k] = det3(M) / det;
    }
    double t = 1.0;
    bool improved = false;
    for (int ls = 0; ls < 12 && !improved; ++ls, t *= 0.5) {
      Spiral q = sp;
      q.p1 -= t * dx[0];
      q.p2 -= t * dx[1];
      q.s -= t * dx[2];
      if (!(q.s > 1e-3)) continue;
      double rq[3];
      residual(q, rq);
      const double fq = rq[0] * rq[0] + rq[1] * rq[1] + rq[2] * rq[2];
      if (fq < f) {
        sp = q;
        std::copy(rq, rq + 3, r);
        f = fq;
        improved = true;
      }
    }
    if (!improved) break;
    res.iterations = it + 1;
  }
  res.spiral = sp;
  res.pos_error = std::sqrt(r[0] * r[0] + r[1] * r[1]);
  res.heading_error = std::fabs(r[2]);
  const double dist = std::sqrt(goal.x * goal.x + goal.y * goal.y);
  double kmax = 0.0;
  for (int i = 0; i <= 12; ++i) kmax = std::max(kmax, std::fabs(SpiralCurvature(sp, sp.s * i / 12.0)));
  res.status = res.pos_error > o.pos_tol || res.heading_error > o.heading_tol ? SpiralStatus::kNoConvergence
               : !(sp.s > 0.0) || sp.s > o.max_length_ratio * std::max(dist, 1e-6) ? SpiralStatus::kBadLength
               : kmax > o.max_curvature ? SpiralStatus::kTooCurved
                                        : SpiralStatus::kOk;
  return res;
}

void ExpectSameBits(const SpiralSolveResult& a, const SpiralSolveResult& b, int i) {
  ASSERT_EQ(a.status, b.status) << i;
  ASSERT_EQ(a.iterations, b.iterations) << i;
  ASSERT_EQ(a.spiral.p0, b.spiral.p0) << i;
  ASSERT_EQ(a.spiral.p1, b.spiral.p1) << i;
  ASSERT_EQ(a.spiral.p2, b.spiral.p2) << i;
  ASSERT_EQ(a.spiral.s, b.spiral.s) << i;
  ASSERT_EQ(a.pos_error, b.pos_error) << i;
  ASSERT_EQ(a.heading_error, b.heading_error) << i;
}

// The batched solver (goals in lockstep, end poses integrated together) gives every goal the bits
// the plain one-goal reference gives it, in batches of every size from 1 to kMaxSpiralBatch, over
// goals the planner meets and beyond (unreachable, too curved, cold and perturbed seeds); and the
// table's SolveAll equals its one-goal Solve.
TEST(SpiralTest, BatchedSolveIsTheOneGoalReferenceBitForBit) {
  Rng rng(17);
  std::vector<Pose2> goals;
  std::vector<Spiral> inits;
  std::vector<double> k0s;
  for (int i = 0; i < 1200; ++i) {
    const Pose2 g{rng.Uniform(0.2, 4.6), rng.Uniform(-3.2, 3.2), rng.Uniform(-1.5, 1.5)};
    const double k0 = rng.Uniform(-1.2, 1.2);
    Spiral init = SpiralInitialGuess(g, k0);
    if (i % 3 == 1) {  // a perturbed seed
      init.p1 += rng.Uniform(-0.2, 0.2);
      init.p2 += rng.Uniform(-0.2, 0.2);
      init.s *= rng.Uniform(0.8, 1.2);
    }
    goals.push_back(g);
    inits.push_back(init);
    k0s.push_back(k0);
  }
  std::vector<SpiralSolveResult> ref(goals.size());
  int ok = 0, not_ok = 0;
  for (std::size_t i = 0; i < goals.size(); ++i) {
    ref[i] = ReferenceSolve(goals[i], inits[i]);
    (ref[i].status == SpiralStatus::kOk ? ok : not_ok) += 1;
    ExpectSameBits(SolveSpiral(goals[i], inits[i]), ref[i], static_cast<int>(i));
  }
  EXPECT_GT(ok, 300);
  EXPECT_GT(not_ok, 100);
  std::size_t i0 = 0;
  for (int size = 1; i0 < goals.size(); size = size % kMaxSpiralBatch + 1) {
    const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(size), goals.size() - i0);
    std::vector<SpiralSolveResult> out(n);
    SolveSpirals(std::span<const Pose2>(goals.data() + i0, n), std::span<const Spiral>(inits.data() + i0, n), out);
    for (std::size_t u = 0; u < n; ++u) ExpectSameBits(out[u], ref[i0 + u], static_cast<int>(i0 + u));
    i0 += n;
  }
  const SpiralLut& lut = SharedSpiralLut(testing::TestLutPath());
  for (std::size_t b = 0; b + 33 <= goals.size(); b += 33) {
    std::vector<SpiralSolveResult> out(33);
    lut.SolveAll(std::span<const Pose2>(goals.data() + b, 33), k0s[b], out);
    for (int u = 0; u < 33; ++u) ExpectSameBits(out[u], lut.Solve(goals[b + u], k0s[b]), static_cast<int>(b) + u);
  }
}

// The batched sampler gives every spiral SampleSpiral's bits, for every sample count it takes and
// batches of 1 .. kMaxSpiralBatch spirals.
TEST(SpiralTest, BatchedSamplingIsSampleSpiralBitForBit) {
  Rng rng(23);
  for (int n = 2; n <= kMaxBatchSamples; ++n) {
    const int M = 1 + (n * 7) % kMaxSpiralBatch;
    std::vector<Spiral> sp(static_cast<std::size_t>(M));
    for (Spiral& q : sp) {
      q = Spiral{rng.Uniform(-1.2, 1.2), rng.Uniform(-1.2, 1.2), rng.Uniform(-1.2, 1.2), rng.Uniform(-0.2, 0.2),
                 rng.Uniform(0.3, 6.0)};
    }
    const std::size_t size = static_cast<std::size_t>(M * n);
    std::vector<double> x(size), y(size), th(size), k(size), s(size);
    SampleSpirals(sp, n, x.data(), y.data(), th.data(), k.data(), s.data());
    std::vector<SpiralPoint> ref(static_cast<std::size_t>(n));
    for (int m = 0; m < M; ++m) {
      SampleSpiral(sp[static_cast<std::size_t>(m)], ref);
      for (int j = 0; j < n; ++j) {
        const std::size_t i = static_cast<std::size_t>(m * n + j);
        ASSERT_EQ(x[i], ref[j].x) << n << " " << m << " " << j;
        ASSERT_EQ(y[i], ref[j].y) << n << " " << m << " " << j;
        ASSERT_EQ(th[i], ref[j].theta) << n << " " << m << " " << j;
        ASSERT_EQ(k[i], ref[j].kappa) << n << " " << m << " " << j;
        ASSERT_EQ(s[i], ref[j].s) << n << " " << m << " " << j;
      }
    }
  }
}

TEST(SpiralTest, UnreachableGoalsAreReportedNotKept) {
  // Straight behind the car, or sideways at 0.3 m: no spiral within the curvature limit.
  const Pose2 sideways{0.3, 2.0, 1.5};
  const SpiralSolveResult r = SolveSpiral(sideways, SpiralInitialGuess(sideways, 0.0));
  EXPECT_NE(r.status, SpiralStatus::kOk);
}

TEST(SpiralTest, LutAndNewtonAgreeAndTheCacheIsVersionedAndChecksummed) {
  SpiralLutGrid g;  // a small grid for the test
  g.x0 = 1.0, g.x1 = 3.0, g.nx = 11;
  g.y0 = -1.0, g.y1 = 1.0, g.ny = 11;
  g.t0 = -0.4, g.t1 = 0.4, g.nt = 5;
  g.k0 = -0.4, g.k1 = 0.4, g.nk = 3;
  const auto dir = testing::MakeTempDir("lut");
  const auto path = dir / "lut.bin";
  bool rebuilt = false;
  std::string why;
  const SpiralLut lut = SpiralLut::LoadOrBuild(path, g, &rebuilt, &why);
  EXPECT_TRUE(rebuilt);
  EXPECT_EQ(why, "missing");
  EXPECT_LT(lut.invalid_cells(), g.cells() / 2);  // unreachable corners (sharp turns close by)
  // Every cell's stored spiral reaches its node (float storage: within 1 mm).
  for (int ik = 0; ik < g.nk; ++ik) {
    for (int it = 0; it < g.nt; ++it) {
      for (int iy = 0; iy < g.ny; iy += 2) {
        for (int ix = 0; ix < g.nx; ix += 2) {
          const Pose2 goal{g.x0 + (g.x1 - g.x0) * ix / (g.nx - 1), g.y0 + (g.y1 - g.y0) * iy / (g.ny - 1),
                           g.t0 + (g.t1 - g.t0) * it / (g.nt - 1)};
          const double k0 = g.k0 + (g.k1 - g.k0) * ik / (g.nk - 1);
          Spiral s;
          if (!lut.Lookup(goal, k0, &s)) {
            // An invalid cell: the cold solver fails there too.
            EXPECT_NE(SolveSpiral(goal, SpiralInitialGuess(goal, k0)).status, SpiralStatus::kOk);
            continue;
          }
          const Pose2 e = SpiralEndPose(s);
          EXPECT_LE(std::hypot(e.x - goal.x, e.y - goal.y), 1e-3);
          // LUT-seeded and cold Newton converge to the same spiral.
          const SpiralSolveResult a = lut.Solve(goal, k0), b = SolveSpiral(goal, SpiralInitialGuess(goal, k0));
          ASSERT_EQ(a.status, SpiralStatus::kOk);
          ASSERT_EQ(b.status, SpiralStatus::kOk);
          EXPECT_NEAR(a.spiral.s, b.spiral.s, 1e-3);
          EXPECT_NEAR(a.spiral.p1, b.spiral.p1, 1e-2);
          EXPECT_NEAR(a.spiral.p2, b.spiral.p2, 1e-2);
          EXPECT_LE(a.iterations, b.iterations);
        }
      }
    }
  }
  // Off-node goals: the LUT seed refines to the goal.
  const SpiralSolveResult r = lut.Solve(Pose2{2.13, 0.37, 0.11}, 0.05);
  ASSERT_EQ(r.status, SpiralStatus::kOk);
  EXPECT_LE(r.pos_error, 1e-3);
  // Reloading reads the cache; a different grid, a corrupt payload or another version rebuilds.
  SpiralLut::LoadOrBuild(path, g, &rebuilt, &why);
  EXPECT_FALSE(rebuilt);
  SpiralLutGrid g2 = g;
  g2.nx = 9;
  SpiralLut::LoadOrBuild(path, g2, &rebuilt, &why);
  EXPECT_TRUE(rebuilt);
  EXPECT_EQ(why, "different grid");
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-5, std::ios::end);
    f.put('\x7f');
  }
  SpiralLut::LoadOrBuild(path, g2, &rebuilt, &why);
  EXPECT_TRUE(rebuilt);
  EXPECT_EQ(why, "checksum mismatch");
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(8);
    f.put('\x09');  // format version
  }
  SpiralLut::LoadOrBuild(path, g2, &rebuilt, &why);
  EXPECT_TRUE(rebuilt);
  EXPECT_NE(why.find("format version"), std::string::npos);
}

}  // namespace
}  // namespace gtos
