#include "common/control/pure_pursuit.h"

#include <algorithm>
#include <cmath>

#include "common/core/error.h"

namespace gtos {

void PurePursuitConfig::Validate() const {
  if (!(lookahead_min > 0.0)) throw Error("pure pursuit: 'lookahead_min' must be > 0");
  if (!(lookahead_gain >= 0.0)) throw Error("pure pursuit: 'lookahead_gain' must be >= 0");
  if (!(lookahead_max >= lookahead_min)) throw Error("pure pursuit: 'lookahead_max' must be >= lookahead_min");
  if (!(speed_preview >= 0.0)) throw Error("pure pursuit: 'speed_preview' must be >= 0");
  if (!(speed_scale > 0.0)) throw Error("pure pursuit: 'speed_scale' must be > 0");
  if (!(wheelbase > 0.0)) throw Error("pure pursuit: 'wheelbase' must be > 0");
  if (!(rear_axle >= 0.0)) throw Error("pure pursuit: 'rear_axle' must be >= 0");
  if (!(max_steer > 0.0)) throw Error("pure pursuit: 'max_steer' must be > 0");
}

PurePursuit::PurePursuit(const RaceLine& line, const PurePursuitConfig& config)
    : line_(&line), config_(config) {
  config_.Validate();
}

CarCommand PurePursuit::Act(const VehicleState& x, PurePursuitMemory* memory) const {
  const ClosedPolyline& path = line_->line;
  const double c = std::cos(x[kPsi]), s = std::sin(x[kPsi]);
  const double rx = x[kX] - config_.rear_axle * c, ry = x[kY] - config_.rear_axle * s;
  const FrenetPoint f = memory->segment < 0 ? path.Project(rx, ry)
                                            : path.ProjectNear(rx, ry, memory->segment);
  memory->segment = f.segment;
  const double v = std::max(0.0, x[kV]);
  const double ld = std::clamp(config_.lookahead_min + config_.lookahead_gain * v,
                               config_.lookahead_min, config_.lookahead_max);
  double gx, gy;
  path.PointAt(f.s + ld, &gx, &gy);
  const double dx = gx - rx, dy = gy - ry;
  const double ly = -s * dx + c * dy;  // lateral offset of the goal in the car frame
  const double dist2 = std::max(dx * dx + dy * dy, 1e-6);
  const double curvature = 2.0 * ly / dist2;
  CarCommand cmd;
  cmd.steer = std::clamp(std::atan(config_.wheelbase * curvature), -config_.max_steer, config_.max_steer);
  // Brake early enough: the P law lags the command by about a / kp.
  double vref = line_->SpeedAt(f.s);
  const double preview = v * config_.speed_preview;
  for (double ds = 0.25; ds <= preview; ds += 0.25) vref = std::min(vref, line_->SpeedAt(f.s + ds));
  cmd.speed = config_.speed_scale * vref;
  return cmd;
}

}  // namespace gtos
