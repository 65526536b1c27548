// Speed profile along a closed path under a friction circle: lateral acceleration v^2 |kappa| and
// longitudinal acceleration share mu * g; acceleration is further capped by the vehicle's a_max
// (falling as a_max v_switch / v above v_switch), braking by a_max. Forward pass (acceleration
// limit), backward pass (braking limit), iterated around the loop until periodic.
#pragma once

#include <vector>

#include "common/sim/vehicle.h"
#include "common/track/track.h"

namespace gtos {

struct VelocityProfileOptions {
  double v_cap = 8.0;             // m/s, like the shipped race lines
  double friction_scale = 1.0;    // fraction of mu * g usable (safety margin)
};

// Curvature of a closed polyline at its points (circumcircle of neighbours +-k points).
std::vector<double> PolylineCurvature(const ClosedPolyline& line, int k = 2);

// Per-point speeds (m/s) for curvature kappa and segment lengths of the closed loop.
std::vector<double> ProfileSpeeds(const std::vector<double>& kappa, const std::vector<double>& ds,
                                  const VehicleParams& params, const VelocityProfileOptions& options);

// Lap time of a closed path driven at the given point speeds (trapezoidal in 1/v).
double LapTime(const std::vector<double>& ds, const std::vector<double>& v);
// The lap time of a race line's own speed profile.
double ProfileLapTime(const RaceLine& line);

// A race line in the TUM layout from any closed path (e.g. a centerline), with speeds from the
// profile above.
RaceLine RaceLineFromPath(const ClosedPolyline& path, const VehicleParams& params,
                          const VelocityProfileOptions& options);

}  // namespace gtos
