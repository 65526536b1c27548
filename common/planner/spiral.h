// Cubic curvature spirals (Kelly & Nagy 2003): kappa(s) is the cubic through the curvatures
// p0..p3 at s = {0, 1/3, 2/3, 1} * S. From the car's pose (the origin, heading 0) and its
// current curvature p0, a spiral ending with curvature p3 = 0 at a goal pose (x, y, theta) is
// found by Newton's method on (p1, p2, S).
#pragma once

#include <span>

namespace gtos {

struct Spiral {
  double p0 = 0, p1 = 0, p2 = 0, p3 = 0, s = 0;  // curvatures (1/m) and length (m)
};

struct SpiralPoint {
  double x = 0, y = 0, theta = 0, kappa = 0, s = 0;
};

struct Pose2 {
  double x = 0, y = 0, theta = 0;
};

// Polynomial coefficients of kappa(s) = a + b s + c s^2 + d s^3.
void SpiralCoefficients(const Spiral& sp, double* a, double* b, double* c, double* d);
double SpiralCurvature(const Spiral& sp, double s);
double SpiralHeading(const Spiral& sp, double s);
// End pose by composite Simpson integration with `intervals` (even) sub-intervals (12: error
// below 1e-6 m for the planner's spirals, far inside the solver's 1 mm tolerance).
Pose2 SpiralEndPose(const Spiral& sp, int intervals = 12);
// Samples n >= 2 points equally spaced in arc length from 0 to S (both included).
void SampleSpiral(const Spiral& sp, std::span<SpiralPoint> out);

struct SpiralSolveOptions {
  double pos_tol = 1e-3;       // m (1 mm: well inside the tracker's error)
  double heading_tol = 1e-3;   // rad
  int max_iterations = 30;
  double max_curvature = 1.35;  // 1/m: the car's tightest turn (wheelbase / tan(max steer))
  double max_length_ratio = 3.0;  // S must be below this times the straight-line distance
};

enum class SpiralStatus { kOk, kNoConvergence, kTooCurved, kBadLength };
const char* SpiralStatusName(SpiralStatus s);

struct SpiralSolveResult {
  Spiral spiral;
  SpiralStatus status = SpiralStatus::kNoConvergence;
  int iterations = 0;
  double pos_error = 0, heading_error = 0;
};

// Nagy & Kelly's initial guess for a goal with end curvature 0.
Spiral SpiralInitialGuess(const Pose2& goal, double kappa0);

// Newton's method from `init` (its p0 is the start curvature, p3 = 0). Allocates nothing.
SpiralSolveResult SolveSpiral(const Pose2& goal, const Spiral& init, const SpiralSolveOptions& o = {});

// SolveSpiral of up to kMaxSpiralBatch goals at once, each from its init: bit for bit the results
// of solving them one by one (the end poses of a Newton step are integrated in one batch).
constexpr int kMaxSpiralBatch = 40;
void SolveSpirals(std::span<const Pose2> goals, std::span<const Spiral> inits, std::span<SpiralSolveResult> out,
                  const SpiralSolveOptions& o = {});

// SampleSpiral of spirals sp[m] with n samples each (2 <= n <= kMaxBatchSamples), bit for bit, into
// rows: sample j of spiral m at [m n + j] of x, y, theta, kappa and s (arc length).
constexpr int kMaxBatchSamples = 33;
void SampleSpirals(std::span<const Spiral> sp, int n, double* x, double* y, double* theta, double* kappa,
                   double* s);

}  // namespace gtos
