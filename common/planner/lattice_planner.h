// The sampling-based lattice planner whose cost weights are the policy
// (docs/method.md#policies-and-the-planner). Per plan: 3 lookahead rows x 11 lateral offsets of
// goals around the race
// line, a cubic spiral from the car to each, 5 speed scales x gamma -> 165 candidates; the
// cheapest collision-free one is tracked by pure pursuit until the next plan (10 Hz).
// Rows: base + {1.2, 1.8, 2.4} m along the line, base = 0.5 + v / 8 m/s (clamped to [0.5, 1.5]);
// the lineage uses +{0.6, 0.9, 1.2}, too short for this car at 8 m/s with bang-bang steering
// (it drifts wide in hairpins and ends in the outer wall).
//
// Costs (theta weights; scalings from the authors' lineage, quirks fixed on purpose):
//   max curvature   w_mc * 2.0 * max_j |kappa_j|          (the lineage uses the mean)
//   arc length      w_al * 0.5 * S
//   hysteresis      w_hys * 0.25 * mean_j |p_j - q_j|^2     p: candidate samples; q: the previous
//                   choice at the same arc length from the car's projection onto it (0 on the first
//                   plan). The lineage sums over points; the mean keeps it independent of N.
//   race line       w_do * 0.1 * (column - centre)^2        (0 .. 2.5 for 11 columns)
//   opponent        w_co * 10 * max(0.5, v - v_opp_along)  when the candidate, driven at its
//                   speed, overlaps the opponent's box predicted at constant velocity, else 0.
//                   (The lineage gives every non-colliding candidate 1.2 and a colliding one with
//                   negative closing speed 1.0, cheaper than not colliding.)
//   speed reward    w_v1 * (max_lattice v + 1 - v)
//   speed x curv.   w_v2 * (max|kappa| - min over candidates of max|kappa|) * v
//   map collision   infinite: the car footprint at any sample pose touches a wall (the same test
//                   as the simulator's), so the planner never picks a path the simulator rejects.
//   closed loop     the cheapest candidates are then simulated with the vehicle model and the
//                   tracker for verify_steps; the first that keeps the footprint off the walls is
//                   taken (candidates are paths, but the car's slip and steering lag decide). The
//                   check also rejects motions that meet the opponent predicted at constant
//                   velocity; crashes remain possible when the opponent changes speed or line.
//   wall margin     margin_cost (fixed) when the footprint grown by map_margin touches a wall: the
//                   lineage's 3000 for EDT <= 0.3 m. It keeps paths off the walls yet lets a car
//                   that starts close to one drive away.
//   tyre limit      the chosen candidate's speed is capped so that v^2 max|kappa| stays below
//                   lateral_accel_fraction * mu g (the lineage has no such cap; without it the car
//                   slides off at racing speed). It is a cap, not a cost: making fast curved
//                   candidates infeasible biases the choice toward wide lines that end in walls.
// Speeds: v = gamma * scale * v_line(goal), scale in {0.2, 0.4, 0.6, 0.8, 1.0}.
#pragma once

#include <array>
#include <cstdint>

#include "common/planner/agent.h"
#include "common/planner/spiral_lut.h"
#include "common/sim/vehicle.h"
#include "common/sim/world.h"
#include "common/track/track.h"

namespace gtos {

struct PlannerConfig {
  static constexpr int kRows = 3, kCols = 11, kSpeeds = 5, kSamples = 20;
  static constexpr int kSpatial = kRows * kCols, kCandidates = kSpatial * kSpeeds;
  std::array<double, kRows> row_offsets = {1.2, 1.8, 2.4};  // m beyond the adaptive base
  double base_min = 0.5, base_max = 1.5, base_speed = 8.0;    // base = min + v (max-min)/speed
  double lateral_half_span = 1.5;                             // offsets -1.5 .. 1.5 m
  std::array<double, kSpeeds> speed_scales = {0.2, 0.4, 0.6, 0.8, 1.0};
  int replan_every = 10;             // simulator steps (10 Hz at dt = 0.01)
  double dt = 0.01;                  // simulator step (s), for the opponent speed estimate
  double track_lookahead_min = 0.8;  // tracker (pure pursuit on the chosen path)
  double track_lookahead_gain = 0.12;
  double track_lookahead_max = 1.5;
  double map_margin = 0.2;           // m: a path whose footprint grown by this touches a wall ...
  double margin_cost = 1000.0;       // ... costs this much (fixed, like the lineage's 3000)
  double lateral_accel_fraction = 1.0;  // speed cap on the chosen path: v^2 max|kappa| <= this x mu g
  int verify_candidates = 8;   // cheapest candidates tried in closed loop (0: no check)
  int verify_steps = 60;       // simulated steps of the check (0.6 s)
  bool verify_opponent = true; // the check also avoids the opponent predicted at constant velocity
  double opponent_margin = 0.15;  // m added on every side of the opponent in that check
  double opponent_cost = 10.0;
  double min_closing_speed = 0.5;
  void Validate() const;
};

enum class PlanStatus : std::uint8_t { kOk = 0, kNoFeasibleCandidate = 1 };

// What one plan saw and chose (for tests, videos and statistics).
struct PlanStats {
  int unreachable = 0;      // goals without a valid spiral (reported, never kept)
  int map_collisions = 0;   // spatial candidates rejected by the footprint check
  int opponent_conflicts = 0;
  int verify_rejections = 0;  // candidates whose simulated tracking touched a wall
  int chosen = -1;          // candidate index = spatial * kSpeeds + speed
  double chosen_cost = 0.0;
};

// Per-car mutable planner memory: a plain copyable value (part of a game-tree snapshot).
struct PlannerMemory {
  bool has_plan = false;
  int chosen_col = PlannerConfig::kCols / 2;
  double speed = 0.0;
  std::array<double, PlannerConfig::kSamples> px{}, py{}, ps{};  // chosen path, world frame
  int line_segment = -1;  // race-line projection hint
  bool has_opp = false;
  double opp_x = 0, opp_y = 0;  // opponent position at the previous plan
  std::int64_t steps = 0;       // tracker steps since start
  bool operator==(const PlannerMemory&) const = default;
};

// Candidate buffers of one plan (scratch, reused, never allocated per plan).
//
// A plan tests a candidate's footprint against the walls only where the test can change the
// choice (the cheapest candidates, and those that decide the least max curvature and the fastest
// lattice speed): a cost without the test is a lower bound of the one with it, so the choice is
// the one testing every candidate would give (tested bit for bit: PlannerTest.TestingTheFootprint...). With
// evaluate_all, every sampled candidate is tested and feasible(), shape_cost and cost describe all
// of them (pictures, tests); otherwise they hold for the tested ones, the others' costs are lower
// bounds, and PlanStats::map_collisions / opponent_conflicts count what was evaluated.
struct PlannerScratch {
  // kOffWalls: off the walls, the margin not tested yet; kNearWall / kClear: both tests done.
  enum Footprint : std::uint8_t { kUntested = 0, kHitsWall, kOffWalls, kNearWall, kClear };
  bool evaluate_all = false;
  std::array<std::array<double, PlannerConfig::kSamples>, PlannerConfig::kSpatial> x{}, y{}, th{};
  std::array<double, PlannerConfig::kSpatial> shape_cost{}, max_kappa{}, length{}, v_goal{};
  std::array<bool, PlannerConfig::kSpatial> sampled{};  // has a spiral (x, y, th hold its samples)
  std::array<Footprint, PlannerConfig::kSpatial> footprint{};
  std::array<double, PlannerConfig::kCandidates> cost{};
  std::array<double, PlannerConfig::kCandidates> opp_cost{};  // the opponent term, where opp_conflict
  std::array<bool, PlannerConfig::kCandidates> opp_conflict{};
  // Footprint tested and off the walls.
  bool feasible(int k) const { return footprint[static_cast<std::size_t>(k)] >= kOffWalls; }
};

// The opponent as the planner observes it.
struct OpponentObservation {
  bool present = false;
  double x = 0, y = 0, yaw = 0;
};

class LatticePlanner {
 public:
  // `line` is the reference the goals are placed around (a race line with a speed profile);
  // the tables are shared read-only.
  LatticePlanner(const TrackModel& track, const RaceLine& line, const SpiralLut& lut,
                 const VehicleParams& vehicle, const PlannerConfig& config = {});

  PlanStatus Plan(const AgentParams& agent, const VehicleState& ego, const OpponentObservation& opp,
                  PlannerMemory* memory, PlannerScratch* scratch, PlanStats* stats = nullptr) const;
  // Pure pursuit on the chosen path (every simulator step).
  CarCommand Track(const VehicleState& ego, const PlannerMemory& memory) const;
  // Plan when due (every replan_every steps), then track. The usual per-step entry point.
  CarCommand Act(const AgentParams& agent, const VehicleState& ego, const OpponentObservation& opp,
                 PlannerMemory* memory, PlannerScratch* scratch, PlanStats* stats = nullptr) const;

  const PlannerConfig& config() const { return config_; }
  const RaceLine& line() const { return *line_; }
  // World-frame samples of a spatial candidate of the last plan (for pictures).
  static void CandidatePath(const PlannerScratch& s, int spatial, const double** x, const double** y);

 private:
  void SetChoice(const AgentParams& agent, const PlannerScratch& sc, int idx, PlannerMemory* mem) const;
  bool VerifyTracking(const VehicleState& ego, const PlannerMemory& trial, const OpponentObservation& opp,
                      double ovx, double ovy) const;

  const TrackModel* track_;
  const RaceLine* line_;
  const SpiralLut* lut_;
  VehicleParams vehicle_;
  PlannerConfig config_;
};

}  // namespace gtos
