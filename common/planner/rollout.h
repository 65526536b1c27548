// Head-to-head (and solo) rollouts of lattice-planner agents, and the basis functions of the
// Objective Space for a segment:
//   f_agg(ego) = (progress of ego) - (progress of opp) during the segment, metres along the track's
//                reference line (the start gap of the scenario is not counted; gap_m reports it);
//   f_res(ego) = mean over the segment's LiDAR steps of min(tau_max, min over beams of r / rdot),
//                rdot = the car's longitudinal speed projected on the beam (v cos(beam angle)),
//                beams with rdot <= 0 count as +inf. Higher f_res = more restrained. (The paper
//                prints a minus sign; GTOS follows its text instead, see
//                docs/choices.md#the-basis-functions.)
// The state at the end of a segment (world + planner memories) is a snapshot that seeds the next.
#pragma once

#include <array>
#include <functional>
#include <span>
#include <vector>

#include "common/control/pure_pursuit.h"
#include "common/planner/agent.h"
#include "common/planner/frenet_planner.h"
#include "common/planner/lattice_planner.h"
#include "common/sim/world.h"

namespace gtos {

// One LiDAR step's contribution to f_res: min(tau_max, min over beams of r / (v cos(angle))),
// beams with v cos(angle) <= 0 counting as +inf (so a stopped or reversing car gives tau_max).
double StepTimeToCollision(const Lidar& lidar, std::span<const float> ranges, double v, double tau_max);
// The same for car `car` of the world at its current step: its LiDAR scan (static map, the other
// cars, noise) and its longitudinal speed. What a rollout adds to f_res at each LiDAR step.
// World::TimeToCollision: bitwise StepTimeToCollision(lidar, world->Scan(car), v, tau_max),
// without computing the whole scan.
double LidarTimeToCollision(World* world, int car, double tau_max);

struct RolloutConfig {
  double duration = 8.0;        // s
  double lidar_hz = 40.0;       // LiDAR rate for f_res (the cars' Hokuyo); <= 0: every step
  double tau_max = 10.0;        // s, cap of one step's time to collision
  bool stop_at_collision = true;  // end the segment at the first collision of any car
  int record_every = 0;         // record poses every k steps (0: no trajectories)
  int stop_after_laps = 0;      // end when every car has completed this many laps (0: never)
  // Car i driven by this pure pursuit (a planner of another kind: it follows its line, blind to
  // the other car) instead of its lattice planner, whose agent θ is then ignored. Not owned.
  std::array<const PurePursuit*, kMaxCars> pursuit{};
  // Car i driven by this Frenet-frame planner (another kind that sees the other car:
  // common/planner/frenet_planner.h) instead of its lattice planner; its dt must be the world's.
  // Not owned. At most one of pursuit[i], frenet[i].
  std::array<const FrenetPlanner*, kMaxCars> frenet{};
  void Validate() const;
};

// Everything that evolves during a race: a plain copyable value.
struct RaceSnapshot {
  WorldState world{};
  std::array<PlannerMemory, kMaxCars> planners{};
  std::array<double, kMaxCars> start_offset{};  // along-track position at progress 0 (car 0 at 0)
  std::array<PurePursuitMemory, kMaxCars> pursuit{};  // cars driven by RolloutConfig::pursuit
  std::array<FrenetMemory, kMaxCars> frenet{};        // cars driven by RolloutConfig::frenet
  bool operator==(const RaceSnapshot&) const = default;
};

struct Overtake {
  double time = 0.0;
  int by = 0;  // the car that moved ahead
};

struct CarOutcome {
  double progress = 0.0;   // m along the reference during the segment
  bool collision = false;  // a collision of this car during the segment
  CollisionKind collision_kind = CollisionKind::kNone;
  int collided_with = -1;
  double collision_time = 0.0;
  double f_agg = 0.0, f_res = 0.0;
  int lidar_steps = 0;
  int overtakes = 0;        // times this car moved ahead of the other
  int infeasible_plans = 0; // plans with no collision-free candidate
  int unreachable_goals = 0;
  int plans = 0;
  std::vector<double> lap_times;  // laps completed during the segment
};

struct PoseSample {
  double t, x, y, yaw, v;
};

struct RolloutResult {
  std::array<CarOutcome, kMaxCars> cars{};
  std::vector<Overtake> overtakes;
  double gap_m = 0.0;  // along-track position of car 0 minus car 1 at the end
  double time = 0.0;   // simulated seconds of the segment
  RaceSnapshot end{};
  std::array<std::vector<PoseSample>, kMaxCars> trajectories;
};

// Called after every simulator step (e.g. to draw video frames); may be empty.
using StepObserver = std::function<void(const World&, const RaceSnapshot&, const PlannerScratch&)>;

class Race {
 public:
  Race(const TrackModel& track, const RaceLine& line, const SpiralLut& lut,
       const VehicleParams& vehicle = {}, const WorldOptions& world = {},
       const PlannerConfig& planner = {});

  // Cars at the given poses (throws gtos::Error when a start is outside the corridor, etc.).
  RaceSnapshot Start(std::span<const CarStart> starts, std::uint64_t seed);
  // Cars on the planner's line at arc length s (+ lateral offset d to the left), speed v.
  static CarStart OnLine(const RaceLine& line, double s, double d, double v);

  // Runs one segment from `from` with one agent per car. With an observer, the planner scratch it
  // is shown describes every candidate of the last plan (PlannerScratch::evaluate_all).
  RolloutResult Run(const RaceSnapshot& from, std::span<const AgentParams> agents,
                    const RolloutConfig& config, const StepObserver& observer = {});

  const World& world() const { return world_; }
  const LatticePlanner& planner() const { return planner_; }

 private:
  const TrackModel* track_;
  World world_;
  LatticePlanner planner_;
  PlannerScratch scratch_;
  FrenetScratch frenet_scratch_;
};

}  // namespace gtos
