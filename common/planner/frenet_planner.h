// A Frenet-frame sampling planner (Werling, Ziegler, Kammel, Thrun, "Optimal Trajectory
// Generation for Dynamic Street Scenarios in a Frenet Frame", ICRA 2010): a planner of another
// kind than the lattice (common/planner/lattice_planner.h), with its own parameterization and
// costs, that follows a race line, sees the other car, avoids it and overtakes it.
//
// Per plan (every replan_every simulator steps, 20 Hz by default), from the start state
// (s, s', s'', d, d', d'') in the frame of the reference line:
//   lateral      quintic d(t): (d0, d0', d0'') -> (d1, 0, 0) at T, d1 in `offsets` (13 end offsets
//                -1.5 .. 1.5 m around the line), T in `times` (0.8 .. 2 s);
//   longitudinal quartic s(t) (velocity keeping): (s0, s0', s0'') -> (v1, 0) at T, v1 from
//                `speed_fractions` of the target speed v_T (the line's speed where the maneuver
//                ends: v_T = v_line(s0 + (s0' + v_T) T / 2)) and, when the other car is ahead,
//                its speed and 1 m/s less (following);
//   after T      the motion continues at d1 and v1 up to the horizon (max of `times`).
// Cost (Werling's form; the lateral part analytic, the longitudinal part on 10 samples):
//   C = k_lat (k_jerk J_d + k_time T + k_offset d1^2) + k_lon (k_jerk J_s + k_time T + k_speed E_v)
// with J = integral over [0, T] of the squared jerk (closed form for the polynomials) and E_v the
// mean squared difference between s' and the line's speed at s over the horizon (speed tracking
// of the race line's profile; beyond T, s' counts as min(v1, line speed): the next plans follow
// the line's speed as far as v1 allows, so a candidate is not charged for a corner it will brake
// for later).
// Candidates are then checked in order of increasing cost (Werling's lazy evaluation); the first
// that passes every check is taken. Checks, on samples every horizon / kSteps:
//   limits over [0, T] (the maneuver; the tail is replaced at the next plan):
//     speed  v <= speed_scale * v_line(s) * (1 + speed_tolerance), s' >= 0;
//     curvature |kappa| <= tan(s_max) / wheelbase;
//     lateral acceleration v^2 |kappa| <= lateral_accel_fraction mu g;
//     longitudinal acceleration in [-brake_fraction a_max, the simulator's limit at v], and the
//     friction circle sqrt(a_lon^2 + a_lat^2) <= total_accel_fraction mu g;
//   collisions over the whole horizon (tail included):
//     walls: the car footprint grown by wall_margin against the occupancy grid (the simulator's
//     own footprint test, common/sim/collision.h);
//     the other car: predicted at constant velocity in the Frenet frame (s' and d' estimated from
//     its positions at the last two plans, the heading offset to the line kept; laterally its box
//     spans both d and d + d' t), grown by the opponent margins (growing with t) when it is ahead
//     or alongside, not grown when it is clearly behind.
//   the wall margin applies from wall_margin_after (0.25 s) on: a car already close to a wall
//   still finds the paths that lead away from it.
// Closed loop: the cheapest candidates that pass are then tracked in simulation (vehicle model,
// tracker, the car's own steering delay line) for verify_steps (0.6 s); the first whose footprint
// stays off the walls and the other car's predicted box is taken (at most verify_candidates
// tried, then the next passing one unverified).
// When no candidate passes, the candidates are checked again against the other car's bare box
// (no margins: they may be violated already) and the cheapest that passes is taken, else the one
// whose first failed sample comes latest (ties: the cheaper): the car brakes or swerves as long as
// it can.
// Start state (temporal consistency, Werling §III): when the car is within reuse_tolerance_d / _v
// of the previous plan at the present time, the derivatives (s', s'', d', d'') come from that plan
// and the position (s, d) from the car; otherwise all from the car, accelerations 0.
// Tracking (every step): the vehicle-model pure pursuit (common/control/pure_pursuit.h:
// ModelPursuitSteer) on the chosen trajectory's path, the pose predicted over the steering delay;
// the speed command is the plan's speed plus its acceleration over the simulator's P gain at the
// point the car projects to.
//
// Constant model apart from mutable state: FrenetPlanner is constant and shared read-only,
// FrenetMemory is the per-car plain value (part of a RaceSnapshot), FrenetScratch holds the
// per-plan buffers (reused; nothing is allocated per plan).
//
// In a race (common/planner/rollout.h): RolloutConfig::frenet[i] = &planner drives car i (its
// agent theta is then ignored) and sees the other car; its memory is RaceSnapshot::frenet[i], so
// snapshots branch and chain as for the lattice planners. E.g. an opponent variant per speed
// scale: FrenetConfig c; c.speed_scale = 0.9; FrenetPlanner p(track, FrenetLine(track, vehicle),
// vehicle, c); the planner's dt must be the world's (checked by Race::Run).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "common/planner/lattice_planner.h"  // OpponentObservation
#include "common/sim/lidar.h"                // OrientedBox
#include "common/sim/vehicle.h"
#include "common/sim/world.h"
#include "common/track/track.h"

namespace gtos {

// x(t) = c0 + c1 t + ... + c5 t^5 meeting (x0, v0, a0) at t = 0 and (x1, v1, a1) at t = T.
struct QuinticPolynomial {
  std::array<double, 6> c{};
  double X(double t) const;
  double V(double t) const;
  double A(double t) const;
  double Jerk(double t) const;
  bool operator==(const QuinticPolynomial&) const = default;
};
QuinticPolynomial QuinticFromBoundary(double x0, double v0, double a0, double x1, double v1, double a1, double T);

// x(t) = c0 + ... + c4 t^4 meeting (x0, v0, a0) at t = 0 and (v1, a1) at t = T (x(T) free).
struct QuarticPolynomial {
  std::array<double, 5> c{};
  double X(double t) const;
  double V(double t) const;
  double A(double t) const;
  double Jerk(double t) const;
  bool operator==(const QuarticPolynomial&) const = default;
};
QuarticPolynomial QuarticFromBoundary(double x0, double v0, double a0, double v1, double a1, double T);

// Integral over [0, T] of the squared third derivative (closed form).
double SquaredJerkIntegral(const QuinticPolynomial& p, double T);
double SquaredJerkIntegral(const QuarticPolynomial& p, double T);

// A state in the frame of a reference line: arc length s (unwrapped: may exceed the line's
// length) and lateral offset d (+ left), with their first and second time derivatives.
struct FrenetState {
  double s = 0.0, s_d = 0.0, s_dd = 0.0;
  double d = 0.0, d_d = 0.0, d_dd = 0.0;
};

// A point moving in the plane: position, heading of its velocity, speed, tangential
// acceleration, curvature of its path.
struct CartesianState {
  double x = 0.0, y = 0.0, theta = 0.0, v = 0.0, a = 0.0, kappa = 0.0;
};

// A closed reference line as a Frenet frame: positions along the polyline, heading and curvature
// interpolated linearly between the vertices (heading of the chord through the neighbours,
// curvature = heading change over +-0.5 m), so that normals, headings and curvatures are
// continuous in s. ToCartesian(s, d) = r(s) + d n(theta(s)); Project inverts it exactly
// (Newton on (p - r(s)) . t(s) = 0), not just to the polyline's own projection.
class FrenetFrame {
 public:
  FrenetFrame() = default;
  explicit FrenetFrame(const ClosedPolyline& line);

  struct Point {
    double x = 0, y = 0, theta = 0, kappa = 0, dkappa = 0;
  };
  // The reference at arc length s (any real s; wraps). `hint` (may be null): a segment index to
  // search from, updated (a walk from the hint: O(1) for nearby s).
  Point At(double s, int* hint = nullptr) const;
  void ToCartesian(double s, double d, double* x, double* y, int* hint = nullptr) const;
  // The full state: position, heading, speed, tangential acceleration and path curvature.
  CartesianState ToCartesian(const FrenetState& f, int* hint = nullptr) const;
  // Frenet coordinates of a point: s in [0, length), d (+ left); the segment is returned in
  // *segment (for the next call's hint; -1 searches globally).
  FrenetPoint Project(double x, double y, int hint = -1) const;
  // The inverse of ToCartesian(FrenetState) (s wrapped into [0, length)).
  FrenetState ToFrenet(const CartesianState& c, int hint = -1, int* segment = nullptr) const;

  // The segment holding arc length s (wrapped), walking from *hint (may be null) and updating it.
  int Segment(double s, int* hint = nullptr) const { return Locate(line_.Wrap(s), hint); }
  double length() const { return line_.length(); }
  const ClosedPolyline& line() const { return line_; }
  double Wrap(double s) const { return line_.Wrap(s); }
  double Delta(double a, double b) const { return line_.Delta(a, b); }

 private:
  int Locate(double s, int* hint) const;  // segment of wrapped s

  ClosedPolyline line_;
  std::vector<double> theta_, kappa_;  // per vertex (theta from atan2; differences are wrapped)
};

struct FrenetConfig {
  static constexpr int kOffsets = 13, kTimes = 4, kFractions = 6, kSpeeds = kFractions + 2;
  static constexpr int kCandidates = kOffsets * kTimes * kSpeeds;
  static constexpr int kSteps = 40;          // check samples over the horizon
  static constexpr int kTrackEvery = 2;      // every 2nd check sample is kept for tracking
  static constexpr int kTrackSamples = kSteps / kTrackEvery + 1;

  std::array<double, kOffsets> offsets = {-1.5, -1.25, -1.0, -0.75, -0.5, -0.25, 0.0,
                                          0.25, 0.5,   0.75,  1.0,  1.25,  1.5};  // m, + left
  std::array<double, kTimes> times = {0.8, 1.2, 1.6, 2.0};  // s, increasing; horizon = last
  std::array<double, kFractions> speed_fractions = {1.0, 0.9, 0.75, 0.55, 0.3, 0.0};
  double follow_speed_drop = 1.0;  // m/s: the second following speed is the other car's minus this
  int replan_every = 5;            // simulator steps (20 Hz at dt = 0.01)
  double dt = 0.01;                // simulator step (s)
  // Costs (Werling's form).
  double k_jerk = 0.01, k_time = 0.1, k_offset = 1.0, k_speed = 1.0, k_lat = 1.0, k_lon = 1.0;
  // Limits.
  double speed_scale = 1.0;        // of the line's speed profile
  double speed_tolerance = 0.03;   // allowed excess over the scaled profile
  double lateral_accel_fraction = 0.85;  // of mu g
  double total_accel_fraction = 0.95;    // of mu g (friction circle)
  double brake_fraction = 0.9;           // of a_max
  double wall_margin = 0.06;       // m grown on every side of the footprint for the wall check ...
  double wall_margin_after = 0.25; // ... from this time on (s); before it the exact footprint
  double opponent_margin_long = 0.25, opponent_margin_lat = 0.12;  // m on every side, at t = 0 ...
  // ... + this per second. Measured on Spielberg (160 paired races, tests/bench/h2h_opponents.sh):
  // 0.15 m/s: 7.5 % of the races end in a collision, the Frenet car ahead at the end of 123;
  // 0.22: 3.8 %, 113; 0.3: 0.6 %, 86 (it no longer passes the default agent from behind).
  double opponent_margin_growth = 0.22;
  double opponent_max_lateral_speed = 1.0;  // m/s: cap of the other car's predicted d'
  double emergency_brake_fraction = 0.8;    // of a_max: the emergency stops of the fallback
  // Start state.
  double reuse_tolerance_d = 0.15, reuse_tolerance_v = 0.6;
  // Closed-loop check: the cheapest candidates that pass the checks are then tracked in
  // simulation (the vehicle model, the tracker, the steering delay line) for verify_steps; one
  // whose footprint touches a wall or the other car's predicted box is rejected. At most
  // verify_candidates per plan (then the next passing candidate is taken unverified); 0: none.
  int verify_candidates = 6;
  int verify_steps = 60;
  // Tracker (pure pursuit on the chosen path).
  double lookahead_min = 0.6, lookahead_gain = 0.10, lookahead_max = 2.0;
  void Validate() const;
};

// Per-car mutable planner memory: a plain copyable value (part of a RaceSnapshot).
struct FrenetMemory {
  bool has_plan = false;
  std::int64_t steps = 0;       // Act calls since the start
  std::int64_t plan_step = 0;   // `steps` at the last plan
  // The chosen trajectory: s(t) (unwrapped arc length) up to T, then s' = s'(T); d(t) up to
  // T_lat (T when 0), then constant.
  QuarticPolynomial lon{};
  QuinticPolynomial lat{};
  double T = 0.0, T_lat = 0.0;
  // Its path, for the tracker: samples every kTrackEvery check steps from the plan's time.
  std::array<double, FrenetConfig::kTrackSamples> px{}, py{}, pv{}, pa{};
  int hint = -1;                // projection hint of the car on the reference
  SteerDelay delay{};           // the steering commands sent (the simulator's delay line, replayed by the closed-loop check)
  // The other car at the last plan (for its velocity estimate).
  bool has_opp = false;
  int opp_hint = -1;
  double opp_s = 0.0, opp_d = 0.0;
  std::int64_t opp_step = 0;    // `steps` when it was observed
  bool operator==(const FrenetMemory&) const = default;
};

// The other car as the plan sees it: its Frenet state and velocity (PredictOpponent turns it into
// boxes over the horizon).
struct FrenetPrediction {
  bool present = false;
  double s = 0.0, d = 0.0;      // s unwrapped in the ego's frame (ego s + wrapped difference)
  double s_d = 0.0, d_d = 0.0;
  double dpsi = 0.0;            // heading minus the reference heading
  bool behind = false;          // clearly behind the ego: its box is not grown
};

// Why a candidate was rejected.
enum class FrenetCheck : std::uint8_t { kOk = 0, kSpeed, kAccel, kCurvature, kWall, kCar, kTracking };
const char* FrenetCheckName(FrenetCheck c);

// One candidate: the two polynomials and their end times.
struct FrenetCandidate {
  QuarticPolynomial lon{};
  QuinticPolynomial lat{};
  double T = 0.0;       // the longitudinal maneuver's end (and the lateral one's unless T_lat > 0)
  double T_lat = 0.0;   // > 0: the lateral maneuver ends here (<= T; the emergency stops)
};
// The candidate's Frenet state at time t (beyond T: constant s'; beyond the lateral end:
// constant d).
FrenetState EvaluateCandidate(const FrenetCandidate& c, double t);

struct FrenetStats {
  int checked = 0;           // candidates checked before one passed (or all)
  std::array<int, 7> rejected{};  // by FrenetCheck
  int verified = 0;          // closed-loop checks run
  int chosen = -1;           // candidate index (offset, time, speed) or -1 when none passed
  double chosen_cost = 0.0;
  bool fallback = false;     // no candidate passed every check: the fallback's choice was taken
  bool reused_start = false; // the start state came from the previous plan
};

// Per-plan buffers (scratch, reused, never allocated per plan).
struct FrenetScratch {
  std::array<QuinticPolynomial, FrenetConfig::kOffsets * FrenetConfig::kTimes> lat{};
  std::array<double, FrenetConfig::kOffsets * FrenetConfig::kTimes> lat_cost{};
  std::array<QuarticPolynomial, FrenetConfig::kTimes * FrenetConfig::kSpeeds> lon{};
  std::array<double, FrenetConfig::kTimes * FrenetConfig::kSpeeds> lon_cost{};
  std::array<bool, FrenetConfig::kTimes * FrenetConfig::kSpeeds> lon_valid{};
  std::array<double, FrenetConfig::kCandidates> cost{};
  std::array<int, FrenetConfig::kCandidates> order{};
  std::array<OrientedBox, FrenetConfig::kSteps + 1> opp_boxes{};
  std::array<CartesianState, FrenetConfig::kSteps + 1> samples{}, best_samples{};
};

class FrenetPlanner {
 public:
  // `line`: the reference line with its speed profile (e.g. FrenetLine below). The planner
  // keeps a pointer to `track` (shared read-only) and copies what it needs of `line`.
  FrenetPlanner(const TrackModel& track, const RaceLine& line, const VehicleParams& vehicle,
                const FrenetConfig& config = {});

  // One plan from the car's state and the other car's observation; writes the chosen trajectory
  // to *memory. Returns false when no candidate passed every check (a fallback was taken).
  bool Plan(const VehicleState& ego, const OpponentObservation& opp, FrenetMemory* memory,
            FrenetScratch* scratch, FrenetStats* stats = nullptr) const;
  // Pure pursuit on the chosen trajectory (every simulator step).
  CarCommand Track(const VehicleState& ego, const FrenetMemory& memory) const;
  // Plan when due (every replan_every calls), then track. The per-step entry point.
  CarCommand Act(const VehicleState& ego, const OpponentObservation& opp, FrenetMemory* memory,
                 FrenetScratch* scratch, FrenetStats* stats = nullptr) const;

  // The checks of one candidate (see the header comment); `opponent`: the other car's predicted
  // boxes at the check samples (kSteps + 1 of them, from PredictOpponent) or empty. Writes the
  // samples (kSteps + 1) and, when rejected, the time of the first failed sample.
  FrenetCheck Check(const FrenetCandidate& c, std::span<const OrientedBox> opponent,
                    std::span<CartesianState> samples, double* fail_time = nullptr) const;
  // The other car's boxes at the check samples (times k * horizon / kSteps), with the margins
  // (unless it is clearly behind or `margins` is false).
  void PredictOpponent(const FrenetPrediction& p, std::span<OrientedBox> boxes, bool margins = true) const;

  const FrenetConfig& config() const { return config_; }
  const FrenetFrame& frame() const { return frame_; }
  double horizon() const { return config_.times.back(); }
  double LineSpeed(double s, int* hint = nullptr) const;  // speed_scale x the line's profile at s

 private:
  FrenetState StartState(const VehicleState& ego, FrenetMemory* mem, bool* reused) const;
  FrenetPrediction Predict(double ego_s, const OpponentObservation& opp, FrenetMemory* mem) const;
  void Store(const FrenetCandidate& c, std::span<const CartesianState> samples, FrenetMemory* mem) const;
  // Every sample of `c` over the horizon (what Check writes when nothing fails).
  void SampleCandidate(const FrenetCandidate& c, std::span<CartesianState> samples) const;
  bool Verify(const VehicleState& ego, const FrenetMemory& trial, std::span<const OrientedBox> opponent) const;

  const TrackModel* track_;
  VehicleParams vehicle_;
  FrenetConfig config_;
  FrenetFrame frame_;
  std::vector<double> speed_;  // per vertex of the reference
  double kappa_max_ = 0.0;
};

// The line the Frenet planner follows by default: the lattice planner's (PlannerLine in
// race_setup.h: the track's race line, or its centerline, as it is, speeds capped by the 0.8 mu g
// profile). The TUM lines pass 0.14-0.16 m from wall cells in places, closer than the footprint's
// half width plus the wall margin: there the planner takes an offset (measured: moving the line
// 0.15 m from the walls changes no lap by more than 0.2 s; 0.25 m costs up to 2.2 s on Monza).
RaceLine FrenetLine(const TrackModel& track, const VehicleParams& vehicle);

}  // namespace gtos
