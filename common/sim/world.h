// N cars stepped together on one track: dynamics, collisions, Frenet progress and lap counting,
// and LiDAR scans on demand.
//
// The constant model (TrackModel, VehicleParams, Lidar) is shared read-only; all mutable
// simulation state is one plain, trivially copyable WorldState value: Snapshot() / Restore() to
// branch a game tree, with bitwise-identical continuations. Scans are not state: a scan is a pure
// function of the state (the noise of car i at step k is drawn from a generator seeded by the
// car's seed and k), computed on request and cached for the current step.
//
// Deliberate differences from f1tenth_gym:
//  * Progress s is the Frenet arc length along the track's reference line (the race line when it
//    has one); laps complete each time a car has travelled one line length from its start, with
//    per-lap times interpolated inside the step (the gym toggles a start zone and reports the
//    2-lap total as "lap time", issue #108).
//  * A car that touches a wall, or another car, is marked crashed and stops (v, yaw rate, slip
//    zeroed, pose kept; it is no longer stepped but stays an obstacle). The gym zeroes the yaw
//    too on a wall hit and leaves cars that touch each other driving through each other.
//  * Which car hit what, and when, is recorded for every car (the gym keeps a flag per car).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "common/sim/collision.h"
#include "common/sim/lidar.h"
#include "common/sim/vehicle.h"
#include "common/track/track.h"

namespace gtos {

inline constexpr int kMaxCars = 4;

enum class CollisionKind : std::uint8_t { kNone = 0, kWall = 1, kCar = 2 };
const char* CollisionKindName(CollisionKind kind);

struct CarCommand {
  double steer = 0.0;  // target steering angle (rad)
  double speed = 0.0;  // target speed (m/s)
};

struct CarStart {
  double x = 0.0, y = 0.0, yaw = 0.0, v = 0.0;
};

struct CarState {
  VehicleState x{};
  SteerDelay delay{};
  std::uint64_t noise_seed = 0;
  // Progress along the reference line.
  double s = 0.0;            // wrapped arc length of the projection
  double progress = 0.0;     // signed distance travelled along the line since the start
  int segment = 0;           // projection hint
  double lateral = 0.0;      // Frenet d (+ left)
  int laps = 0;
  double last_lap_end = 0.0;  // time the last lap ended (0 at the start)
  double last_lap_time = 0.0;
  // Collisions.
  bool crashed = false;
  CollisionKind collision = CollisionKind::kNone;
  int collided_with = -1;  // other car's index for kCar
  double collision_time = 0.0;
  // Member-wise (not memcmp: padding bytes are not copied reliably).
  bool operator==(const CarState&) const = default;
};

struct WorldState {
  double time = 0.0;
  std::int64_t step = 0;
  int num_cars = 0;
  std::array<CarState, kMaxCars> cars{};
  bool operator==(const WorldState&) const = default;
};

struct WorldOptions {
  double dt = 0.01;
  LidarConfig lidar{};
  bool stop_on_collision = true;  // crashed cars stop (see above); false: record and keep going
  void Validate() const;
};

// What happened to each car in one step.
struct StepEvents {
  std::array<bool, kMaxCars> lap_completed{};
  std::array<double, kMaxCars> lap_time{};
  std::array<bool, kMaxCars> collided{};  // a new collision this step
};

class World {
 public:
  World(const TrackModel& track, const VehicleParams& params, const WorldOptions& options = {});

  // Places the cars; throws gtos::Error when a start lies outside the drivable corridor,
  // touches a wall or another car.
  void Reset(std::span<const CarStart> starts, std::uint64_t seed);

  // Advances all cars by one dt with the given commands (one per car). Allocates nothing.
  void Step(std::span<const CarCommand> commands, StepEvents* events = nullptr);

  // LiDAR scan of a car at the current step (static map, other cars as rectangles, noise).
  std::span<const float> Scan(int car) { return ScanBeams(car, 0, lidar_.beams()); }
  // Only beams [first, last) of that scan (each the same number as in the full scan); the span
  // covers all beams, the others hold whatever was there.
  std::span<const float> ScanBeams(int car, int first, int last);
  // min(tau_max, min over the beams of car's scan at the current step with v cos(angle) > 0 of
  // r / (v cos(angle))), v the car's speed: Lidar::MinTimeToCollision, bitwise what
  // StepTimeToCollision gives on Scan(car), without the whole scan. Allocates nothing.
  double TimeToCollision(int car, double tau_max);

  const WorldState& state() const { return state_; }
  WorldState Snapshot() const { return state_; }
  void Restore(const WorldState& s);

  OrientedBox Footprint(int car) const;
  const TrackModel& track() const { return *track_; }
  const VehicleParams& params() const { return params_; }
  const WorldOptions& options() const { return options_; }
  const Lidar& lidar() const { return lidar_; }

 private:
  void UpdateProgress(CarState* car, StepEvents* events, int index, double t0);
  void DetectCollisions(StepEvents* events);
  void MarkCrash(int car, CollisionKind kind, int other, StepEvents* events);

  const TrackModel* track_;
  VehicleParams params_;
  WorldOptions options_;
  Lidar lidar_;
  WorldState state_;
  // Scan cache (not state).
  std::vector<float> scans_;  // kMaxCars * beams
  std::vector<float> ttc_scratch_;  // beams
  std::array<std::int64_t, kMaxCars> scan_step_{};
  std::array<int, kMaxCars> scan_first_{}, scan_last_{};  // the beams the cached scan holds
};

}  // namespace gtos
