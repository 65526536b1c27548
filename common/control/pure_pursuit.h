// Pure pursuit following a race line: steer toward the point one lookahead distance ahead of
// the car's projection on the line; speed from the line's profile.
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
  void Validate() const;
};

// Mutable per-car memory of the tracker (projection hint).
struct PurePursuitMemory {
  int segment = -1;
};

class PurePursuit {
 public:
  PurePursuit(const RaceLine& line, const PurePursuitConfig& config = {});
  CarCommand Act(const VehicleState& x, PurePursuitMemory* memory) const;
  const PurePursuitConfig& config() const { return config_; }

 private:
  const RaceLine* line_;
  PurePursuitConfig config_;
};

}  // namespace gtos
