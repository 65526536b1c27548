// Pure pursuit following a race line: steer toward the point one lookahead distance ahead of
// the car's projection on the line; speed from the line's profile.
//
// Two forms (PurePursuitConfig::model):
//  * geometric (default): the classic kinematic law at the rear axle along the body axis,
//    steer = atan(wheelbase * curvature of the arc to the goal).
//  * vehicle model: the same arc, but for the point the simulator integrates and collides (the
//    centre of gravity), from the pose predicted over the steering delay, along the direction the
//    car moves in steady state on the line (psi + beta); the arc's curvature becomes a steering
//    angle through the single-track model's steady state, with the understeer of its linear tyres
//    under the load transfer of the acceleration the speed command will cause
//    (common/sim/vehicle.h). At high lateral acceleration the geometric law commands too little
//    steer twice over: the rear axle slides outward (it moves ~0.14 rad off the body axis at
//    8 m/s^2) and accelerating out of a corner unloads the front axle (at 7.3 m/s^2 lateral,
//    accelerating at 3.4 m/s^2 triples the understeer angle, 0.020 -> 0.065 rad), so the car drifts outward until the lateral error makes
//    up the difference (0.19 m on a 3 m circle at 5 m/s; tests/control).
#pragma once

#include "common/sim/vehicle.h"
#include "common/sim/world.h"
#include "common/track/track.h"

namespace gtos {

struct PurePursuitConfig {
  double lookahead_min = 0.6;    // m
  double lookahead_gain = 0.10;  // s: lookahead = clamp(min + gain * v, min, max)
  double lookahead_max = 2.0;    // m
  double speed_scale = 1.0;      // multiplies the line's speed
  double speed_preview = 0.4;    // s: command the lowest line speed within v * preview ahead
  double wheelbase = 0.3302;     // m
  double rear_axle = 0.17145;    // m behind the state (x, y): pure pursuit geometry is the rear axle's
  double max_steer = 0.4189;     // rad
  // The vehicle-model form (see above); `vehicle` is the simulated car (its tyres, load transfer,
  // P speed law and limits), `delay` the time the steering command waits before it acts (the
  // simulator's steer_delay_steps * dt). The geometric fields above (wheelbase, rear_axle,
  // max_steer) are unused in this form: the vehicle's own are.
  bool model = false;
  VehicleParams vehicle{};
  double delay = 0.0;            // s
  void Validate() const;
};

// Mutable per-car memory of the tracker (projection hint).
struct PurePursuitMemory {
  int segment = -1;
  bool operator==(const PurePursuitMemory&) const = default;
};

// The steering law of the vehicle-model form (above) for any path: the angle that takes the
// centre of gravity, at (cx, cy) with body heading psi when the command acts, on the arc to the
// goal (gx, gy), with the steady-state slip feedforward of a path of curvature kappa_path driven
// under speed command speed_cmd from state x. Used by PurePursuit and by planners that track
// their own paths (common/planner/frenet_planner).
double ModelPursuitSteer(const VehicleParams& p, const VehicleState& x, double cx, double cy, double psi,
                         double gx, double gy, double kappa_path, double speed_cmd);

class PurePursuit {
 public:
  PurePursuit(const RaceLine& line, const PurePursuitConfig& config = {});
  CarCommand Act(const VehicleState& x, PurePursuitMemory* memory) const;
  const PurePursuitConfig& config() const { return config_; }

 private:
  double SpeedCommand(double s, double v) const;
  CarCommand ActGeometric(const VehicleState& x, PurePursuitMemory* memory) const;
  CarCommand ActModel(const VehicleState& x, PurePursuitMemory* memory) const;

  const RaceLine* line_;
  PurePursuitConfig config_;
};

}  // namespace gtos
