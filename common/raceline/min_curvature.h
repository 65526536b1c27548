// Minimum-curvature race line (Heilmeier et al., Vehicle System Dynamics 58(10), 2020), solved as
// a sparse QP (common/raceline/sparse_qp.h, CHOLMOD) and iterated (IQP) until the linearisation
// error of the curvature is below a tolerance.
//
// Per iteration, on a reference line r_i (equal arc steps h, closed uniform cubic spline):
//  * decision α_i: the shift along the unit LEFT normal n_i (GTOS's Frenet convention, d > 0 left;
//    TUM's opt_min_curv uses the right normal), path point p_i = r_i + α_i n_i;
//  * lifted sparse QP in x = [α, D̂x, D̂y, M̂x, M̂y, κ] (6N unknowns): the spline's knot derivatives
//    D̂ = D/h, M̂ = M/h² of the shifted points are tied to α by the circulant spline equations
//    (equalities), κ_i is the curvature linearised in all four derivatives at the reference
//    (a first-order Taylor expansion; freezing x', y' as in TUM's code would make a circle's
//    curvature grow when it is pushed outwards), the objective is Σ κ_i²;
//  * bounds α_i ∈ [lo_i, hi_i] from the drivable corridor measured on the map: the points along
//    the normal whose distance to the nearest wall cell centre is at least half the car width plus
//    a safety margin; |κ_i| <= curvature_limit.
// The new path is re-sampled at equal steps and becomes the next reference (TUM iqp_handler: the
// first iters_min steps are damped by k/iters_min), until max |κ_lin − κ_true| <= 0.01 rad/m.
// Two phases (MinCurvatureOptions::tum_phase): TUM's frozen-tangent linearisation first, then the
// exact one; see there.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "common/raceline/sparse_qp.h"
#include "common/raceline/velocity_profile.h"
#include "common/sim/vehicle.h"
#include "common/track/track.h"

namespace gtos {

struct MinCurvatureOptions {
  double step = 0.4;                  // m, spacing of the reference points of the QP
  double safety_margin = 0.12;        // m beyond half the car width (VehicleParams::width / 2)
  double curvature_limit = 1.0;       // rad/m (the F1TENTH car turns at most ~1.35 rad/m)
  int iters_min = 3;                  // TUM iqp_iters_min
  int iters_max = 40;                 // of phase 1
  int iters_exact = 10;               // of phase 2
  // Phase 1 (TUM): IQP with x', y' frozen, damped for iters_min steps, until its curvature error
  // is below the tolerance; it finds the outside-inside-outside line of a corner. Phase 2: the
  // exact first-order linearisation from there (the true stationary point of Σκ²), with a trust
  // region. Without phase 1 the exact IQP from the centerline settles in the local minimum that
  // hugs the outer wall through hairpins.
  bool tum_phase = true;
  // Phase 2 stops when this many iterations in a row did not improve the best line (∫κ² ds of
  // the spline through the iterate, among iterates that are accurate and keep the clearance).
  int patience = 3;
  // Largest shift per IQP step (m): the curvature is linearised, so long steps from a poor
  // reference overshoot (a trust region on the Gauss-Newton step). The IQP stops only on a
  // step that this did not limit.
  double trust_region = 0.3;
  double curvature_error_allowed = 0.01;  // rad/m, TUM iqp_curverror_allowed
  double corridor_search = 4.0;       // m along each normal to look for the walls
  double output_step = 0.2;           // m, spacing of the output line (TUM: 0.2 m)
  // QP settings: the early IQP steps need no accuracy (their linearisation is poor anyway), so
  // ADMM stops at 2000 iterations; the last steps polish to ~1e-12 within a few hundred.
  SparseQpSettings qp = [] {
    SparseQpSettings q;
    q.max_iter = 2000;
    return q;
  }();
  void Validate() const;              // throws gtos::Error naming the field
};

// One linearised QP on a given closed reference (also the unit the tests check).
struct MinCurvatureQpInput {
  std::vector<double> x, y;    // reference points (closed, equally spaced works best)
  std::vector<double> lo, hi;  // bounds on α (m, + left); lo > hi makes the QP infeasible
  double curvature_limit = 1e9;
  // TUM's linearisation: x', y' frozen at the reference, only x'', y'' follow α (an
  // approximation that misses the shortening of a pushed-in arc; used as the first phase).
  bool frozen_tangent = false;
};

struct MinCurvatureQpOutput {
  std::vector<double> alpha;      // m, along the left normals
  std::vector<double> nx, ny;     // unit left normals of the reference
  std::vector<double> kappa_lin;  // linearised curvature at the solution
  std::vector<double> kappa_true; // curvature of the spline through r + α n
  double curvature_error = 0.0;   // max |kappa_lin - kappa_true|
  SparseQp problem;               // the QP that was solved (for cross-checks)
  SparseQpResult qp;
};

MinCurvatureQpOutput SolveMinCurvatureQp(const MinCurvatureQpInput& in,
                                         const SparseQpSettings& settings = {});

// Distance (m) from (x, y) to the nearest occupied cell centre, exact (the distance transform of
// the cell holding the point bounds the search); 0 outside the map.
// When wx, wy are given, they receive the nearest occupied cell centre.
double ExactWallDistance(const OccupancyMap& map, double x, double y, double* wx = nullptr,
                         double* wy = nullptr);

// Bounds on the shift along the unit normal (nx, ny) at (x, y): the interval of points within
// `search` of (x, y), reached without leaving the corridor, whose ExactWallDistance is at least
// `clearance`. When no point along the normal has that clearance, returns lo > hi with
// hi - lo = -2 (clearance - best clearance found), i.e. how much too narrow the corridor is.
void CorridorBounds(const TrackModel& track, double x, double y, double nx, double ny,
                    double clearance, double search, double* lo, double* hi);

struct MinCurvatureIteration {
  int phase = 2;                  // 1: TUM linearisation, 2: exact linearisation
  int qp_iterations = 0;
  double primal_residual = 0.0, dual_residual = 0.0;
  bool polished = false;
  double curvature_error = 0.0;   // rad/m
  double max_abs_alpha = 0.0;     // m
  double objective = 0.0;         // Σ κ_lin² of the QP
  double true_objective = 0.0;    // ∫ κ² ds of the spline through the new points (1/m)
  double clearance_deficit = 0.0; // m, worst approach below the clearance between the knots
};

struct MinCurvatureResult {
  RaceLine line;                  // TUM layout at output_step, speeds from the profile
  std::vector<MinCurvatureIteration> iterations;
  bool converged = false;         // curvature error below the tolerance within iters_max
  double solve_time_s = 0.0;      // wall time of the whole optimisation
  double clearance = 0.0;         // m, the wall clearance imposed (half width + margin)
  int reference_points = 0;
};

// Throws gtos::Error on bad input (centerline open, too few points, non-finite values) and when
// the corridor is too narrow for the car plus margin somewhere (naming the arc length).
MinCurvatureResult OptimizeMinCurvature(const TrackModel& track, const VehicleParams& params,
                                        const MinCurvatureOptions& options,
                                        const VelocityProfileOptions& profile);

// The same figures for any closed line, measured one way: an interpolating closed cubic spline
// through the line's points sampled at `step` (so that two lines are compared at the same
// sampling), curvature from the spline's derivatives, speeds from ProfileSpeeds.
struct LineMetrics {
  double length = 0.0;             // m
  double sum_curvature_sq = 0.0;   // ∫ κ² ds (1/m), Σ κ_j² · step
  double max_abs_curvature = 0.0;  // rad/m
  double lap_time = 0.0;           // s, of the velocity profile
  double min_wall_clearance = 0.0; // m, ExactWallDistance over the samples
  double max_speed = 0.0, min_speed = 0.0;
};
LineMetrics EvaluateLine(const ClosedPolyline& line, const TrackModel& track,
                         const VehicleParams& params, const VelocityProfileOptions& profile,
                         double step = 0.1);

// Writes a race line in the TUM CSV format (three comment lines, `;`-separated, 7 decimals, the
// closing row repeating the first point with s = length). Throws gtos::Error naming the file.
void WriteRaceLineCsv(const RaceLine& line, const std::filesystem::path& path,
                      const std::string& comment);

// Checks a centerline before optimisation (closed loop, enough points, finite values).
void ValidateCenterlineForOptimization(const Centerline& c, const std::string& where);

}  // namespace gtos
