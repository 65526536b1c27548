// Minimum-curvature race line (Heilmeier et al., Vehicle System Dynamics 58(10), 2020), solved as
// a sparse QP (common/raceline/sparse_qp.h: interior point, SuiteSparse LDL) and iterated (IQP)
// until the linearisation error of the curvature is below a tolerance.
//
// Per iteration, on a reference line r_i (equal arc steps h, closed uniform cubic spline):
//  * decision α_i: the shift along the unit LEFT normal n_i (GTOS's Frenet convention, d > 0 left;
//    TUM's opt_min_curv uses the right normal), path point p_i = r_i + α_i n_i;
//  * lifted sparse QP in x = [α, D̂x, D̂y, M̂x, M̂y, r] (6N unknowns): the spline's knot derivatives
//    D̂ = D/h, M̂ = M/h² of the shifted points are tied to α by the circulant spline equations
//    (equalities); r_i is the objective's residual linearised in all four derivatives at the
//    reference (a first-order Taylor expansion; freezing x', y' as in TUM's code would make a
//    circle's curvature grow when it is pushed outwards): r_i = κ_i |D̂_i|^{1/2}, so that
//    Σ r_i² ≈ ∫ κ² ds / h (TUM: r_i = κ_i, Σ κ² over the knots, which counts a corner's knots
//    rather than its length); plus optionally a length term (MinCurvatureOptions::length_weight);
//  * bounds α_i ∈ [lo_i, hi_i] from the drivable corridor measured on the map: the points along
//    the normal whose distance to the nearest wall cell centre is at least half the car width plus
//    a safety margin; the same for each segment's midpoint (a row linear in α and D̂, so that the
//    spline between the knots keeps the clearance too); |κ_i| <= curvature_limit.
// The step is taken only when it lowers the measured objective (a trust region on |α| keeps the
// linearisation valid); the new path is re-sampled at equal steps and becomes the next reference,
// until a step inside the trust region is accurate (max |κ_lin − κ_true| <= 0.01 rad/m) and no
// longer improves the line. TUM's own IQP (frozen tangents, knot sum, damped first steps) can run
// first (MinCurvatureOptions::tum_phase).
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
  // Phase 1 (optional, off by default): TUM's IQP (iqp_handler.py): frozen x', y', Σ κ² over
  // the knots, the first iters_min steps damped by k/iters_min, re-sampled after every step,
  // until its curvature error is below the tolerance (at most iters_max steps). It can
  // oscillate around the tolerance instead of settling (MoscowRaceway at 0.23 m clearance: 40
  // steps), and phase 2 after it ends on about the same line as phase 2 alone (within 0.5 % of
  // ∫κ² ds on the shipped tracks) in about twice the time, so it is off.
  bool tum_phase = false;
  int iters_min = 3;                  // TUM iqp_iters_min
  int iters_max = 40;                 // of phase 1
  // Phase 2: Gauss-Newton on ∫κ² ds (MinCurvatureQpInput::arc_length_weighted) with the exact
  // linearisation, in a trust region |α| <= delta that starts at trust_region, doubles after
  // good long steps up to trust_region_max and shrinks after steps that did not lower the
  // measured ∫κ² ds (which are not taken).
  int iters_exact = 40;
  double trust_region = 0.3;          // m
  double trust_region_max = 1.2;      // m
  // Phase 2 minimises ∫κ² ds + w · L (L the line's length; w in 1/m²). w = 0 is the pure
  // minimum-curvature line. Under a speed cap, curvature below κ_cap = a / v_cap² (a the
  // profile's friction limit; 0.16 rad/m for the F1TENTH car at 8 m/s) costs no speed, yet the
  // pure line pays length for it: it takes hairpins along the outer wall (a longer arc has less
  // ∫κ² ds = θ/R) and is 3 % slower than the shipped line on Oschersleben. On a free arc,
  // θ/R + wθR is least at R = 1/√w; length_weight < 0 (automatic) takes w = 2 κ_cap², i.e. that
  // radius at v_cap² / (√2 a), inside the range where a wider arc gains no speed (the factor 2 is
  // the choice of a sweep on the shipped tracks, tests/raceline/shipped_tracks_test.cc: with it
  // the line has both less ∫κ² ds and a lap time within 1 % of the shipped line in the same
  // corridor). Without a binding cap (large v_cap) w tends to 0.
  double length_weight = -1.0;
  double curvature_error_allowed = 0.01;  // rad/m, TUM iqp_curverror_allowed
  double corridor_search = 4.0;       // m along each normal to look for the walls
  double output_step = 0.2;           // m, spacing of the output line (TUM: 0.2 m)
  // QP settings (interior point; ADMM only to certify an infeasible corridor).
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
  // Optional bounds (m) on the shift of each segment's midpoint (i to i+1) along the reference's
  // normal there: the corridor between the knots. Empty: knots only.
  std::vector<double> mid_lo, mid_hi;
  double curvature_limit = 1e9;
  // TUM's linearisation: x', y' frozen at the reference, only x'', y'' follow α (an
  // approximation that misses the shortening of a pushed-in arc; used as the first phase).
  bool frozen_tangent = false;
  // Objective Σ κ_i² |D̂_i| ≈ ∫ κ² ds / h (the summed squared curvature per metre of line that
  // the comparison measures) instead of TUM's Σ κ_i² over the knots, which counts a corner's
  // knots, not its length, and so over-rewards pushing a corner outwards (its knots spread).
  bool arc_length_weighted = false;
  // Adds w Σ_i |D̂_i| ≈ w L / h (L the line's length) to the objective (1/m², with
  // arc_length_weighted: the objective is then (∫κ² ds + w L) / h).
  double length_weight = 0.0;
};

struct MinCurvatureQpOutput {
  std::vector<double> alpha;      // m, along the left normals
  std::vector<double> nx, ny;     // unit left normals of the reference
  std::vector<double> kappa_lin;  // linearised curvature at the solution
  std::vector<double> kappa_true; // curvature of the spline through r + α n
  double curvature_error = 0.0;   // max |kappa_lin - kappa_true|
  double model_objective_at_zero = 0.0;  // the QP's objective at α = 0 (the reference itself)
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
  QpMethod qp_method = QpMethod::kInteriorPoint;
  bool accepted = true;           // phase 2: the step was taken (it lowered ∫κ² ds)
  double trust_region = 0.0;      // m, phase 2
  double primal_residual = 0.0, dual_residual = 0.0;
  bool polished = false;
  double curvature_error = 0.0;   // rad/m
  double max_abs_alpha = 0.0;     // m
  double objective = 0.0;         // the QP's objective (Σ κ_lin², or Σ r_lin² when weighted)
  double true_objective = 0.0;    // ∫ κ² ds + length_weight · L of the spline through the new points
  double sum_curvature_sq = 0.0;  // its ∫ κ² ds (1/m), 0.1 m samples
  double max_abs_curvature = 0.0; // rad/m, on the same samples
  double clearance_deficit = 0.0; // m, worst approach below the clearance between the knots
};

struct MinCurvatureResult {
  RaceLine line;                  // TUM layout at output_step, speeds from the profile
  std::vector<MinCurvatureIteration> iterations;
  bool converged = false;         // phase 2 converged (see MinCurvatureOptions) within iters_exact
  double solve_time_s = 0.0;      // wall time of the whole optimisation
  double solve_cpu_s = 0.0;       // CPU time of the same (std::clock)
  double clearance = 0.0;         // m, the wall clearance imposed (half width + margin)
  double length_weight = 0.0;     // 1/m², the w used (MinCurvatureOptions::length_weight)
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
