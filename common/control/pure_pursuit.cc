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
  if (!(delay >= 0.0 && delay <= 1.0)) throw Error("pure pursuit: 'delay' must be in [0, 1] s");
  if (model) vehicle.Validate("pure pursuit: vehicle");
}

PurePursuit::PurePursuit(const RaceLine& line, const PurePursuitConfig& config)
    : line_(&line), config_(config) {
  config_.Validate();
}

CarCommand PurePursuit::Act(const VehicleState& x, PurePursuitMemory* memory) const {
  return config_.model ? ActModel(x, memory) : ActGeometric(x, memory);
}

double PurePursuit::SpeedCommand(double s_line, double v) const {
  // Brake early enough: the P law lags the command by about a / kp.
  double vref = line_->SpeedAt(s_line);
  const double preview = v * config_.speed_preview;
  for (double ds = 0.25; ds <= preview; ds += 0.25) vref = std::min(vref, line_->SpeedAt(s_line + ds));
  return config_.speed_scale * vref;
}

CarCommand PurePursuit::ActGeometric(const VehicleState& x, PurePursuitMemory* memory) const {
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
  cmd.speed = SpeedCommand(f.s, v);
  return cmd;
}

double ModelPursuitSteer(const VehicleParams& p, const VehicleState& x, double cx, double cy, double psi,
                         double gx, double gy, double kappa_path, double speed_cmd) {
  const double v = std::max(0.0, x[kV]);
  // Steady state of the single-track model (vehicle.cc: Derivative) on that curvature: each axle
  // carries its share of the lateral acceleration v^2 kappa, l_other / L of it, on its load
  // m (g l_other -+ a h) / L, a being the acceleration the simulator will apply for this speed
  // command; its slip angle is force / (mu C_S load). Then delta = L kappa + alpha_f - alpha_r and
  // the side slip of the centre of gravity is beta = lr kappa - alpha_r.
  // These are feedforward terms of the line, not of the measured slip: steering along the
  // measured psi + beta feeds the fast side-slip response back and oscillated into the walls
  // within seconds at 8 m/s.
  double beta, alpha_f = 0.0, alpha_r = 0.0;
  const bool dynamic = std::fabs(x[kV]) >= p.kinematic_below;
  if (dynamic) {
    const double a = AccelConstraint(x[kV], CommandToInput(0.0, speed_cmd, x, p).accel, p);
    const double front = std::max(p.g * p.lr - a * p.h, 0.1 * p.g * p.lr);
    const double rear = std::max(p.g * p.lf + a * p.h, 0.1 * p.g * p.lf);
    const double ay = v * v * kappa_path;
    alpha_f = ay * p.lr / (p.mu * p.C_Sf * front);
    alpha_r = ay * p.lf / (p.mu * p.C_Sr * rear);
    beta = p.lr * kappa_path - alpha_r;
  } else {
    beta = std::atan(p.lr * kappa_path);  // kinematic model about the centre of gravity
  }
  // Pure pursuit for the centre of gravity moving along psi + beta: the arc to the goal.
  const double c = std::cos(psi + beta), s = std::sin(psi + beta);
  const double dx = gx - cx, dy = gy - cy;
  const double lateral = -s * dx + c * dy;
  const double curvature = 2.0 * lateral / std::max(dx * dx + dy * dy, 1e-6);
  const double lwb = p.wheelbase();
  const double steer = dynamic ? lwb * curvature + alpha_f - alpha_r : std::atan(lwb * curvature);
  return std::clamp(steer, p.s_min, p.s_max);
}

CarCommand PurePursuit::ActModel(const VehicleState& x, PurePursuitMemory* memory) const {
  const VehicleParams& p = config_.vehicle;
  const ClosedPolyline& path = line_->line;
  const double v = std::max(0.0, x[kV]);
  // The pose when this steering command acts (after the simulator's steering delay): the centre
  // of gravity moved along its velocity, the body turned at its present yaw rate.
  const double tau = config_.delay;
  const double cx = x[kX] + v * std::cos(x[kPsi] + x[kBeta]) * tau;
  const double cy = x[kY] + v * std::sin(x[kPsi] + x[kBeta]) * tau;
  const double psi = x[kPsi] + x[kPsiDot] * tau;
  const FrenetPoint f = memory->segment < 0 ? path.Project(cx, cy) : path.ProjectNear(cx, cy, memory->segment);
  memory->segment = f.segment;
  const double ld = std::clamp(config_.lookahead_min + config_.lookahead_gain * v,
                               config_.lookahead_min, config_.lookahead_max);
  double gx, gy, lx, ly;
  path.PointAt(f.s + ld, &gx, &gy);
  path.PointAt(f.s, &lx, &ly);
  CarCommand cmd;
  cmd.speed = SpeedCommand(f.s, v);
  // The line's curvature over the lookahead: the arc tangent to the line at f.s through the goal
  // (what pure pursuit commands on the line; smoother than the pointwise curvature).
  const double th = path.HeadingAt(f.s);
  const double ex = gx - lx, ey = gy - ly;
  const double kappa_line = 2.0 * (-std::sin(th) * ex + std::cos(th) * ey) / std::max(ex * ex + ey * ey, 1e-6);
  cmd.steer = ModelPursuitSteer(p, x, cx, cy, psi, gx, gy, kappa_line, cmd.speed);
  return cmd;
}

}  // namespace gtos
