// F1TENTH vehicle: CommonRoad single-track (ST) model with side slip, the kinematic
// centre-of-gravity form below 0.5 m/s, and the gym's command conversion
// ([steer angle, speed] -> [steering velocity, acceleration]) with its steering delay.
//
// Baseline: f1tenth_gym v0.2.1 (4fdb9c7), the gym of the paper's era, checked bit-for-bit against
// tests/data/golden. Deliberate differences, each tested or documented where it is made:
//  * Low-speed branch (|v| < 0.5 m/s): the centre-of-gravity kinematic model of gym v1.0
//    (PR #86) instead of v0.2's rear-axle KS form with beta frozen (issue #51: inconsistent
//    reference point). |v| (not the signed v of v1.0), so reversing fast uses the ST model.
//  * Everything above 0.5 m/s, the constraints per RK4 stage, the 2-step steering delay,
//    bang-bang steering and the P speed law are the gym's, including the delta overshoot past
//    s_max that per-stage constraints cause (golden scenario e).
#pragma once

#include <array>
#include <filesystem>
#include <string>

namespace gtos {

struct VehicleParams {
  double mu = 1.0489;        // friction coefficient
  double C_Sf = 4.718;       // front cornering stiffness coefficient (1/rad)
  double C_Sr = 5.4562;      // rear cornering stiffness coefficient (1/rad)
  double lf = 0.15875;       // CoG to front axle (m)
  double lr = 0.17145;       // CoG to rear axle (m)
  double h = 0.074;          // CoG height (m)
  double m = 3.74;           // mass (kg)
  double I = 0.04712;        // yaw moment of inertia (kg m^2)
  double s_min = -0.4189;    // steering angle limits (rad)
  double s_max = 0.4189;
  double sv_min = -3.2;      // steering velocity limits (rad/s)
  double sv_max = 3.2;
  double v_switch = 7.319;   // speed above which the acceleration limit falls as 1/v (m/s)
  double a_max = 9.51;       // maximum longitudinal acceleration (m/s^2)
  double v_min = -5.0;       // speed limits (m/s)
  double v_max = 20.0;
  double width = 0.31;       // footprint (m)
  double length = 0.58;
  double g = 9.81;           // gravity, hard-coded in the gym
  double kinematic_below = 0.5;  // |v| below which the kinematic model is used (m/s)
  int steer_delay_steps = 2;     // the gym's steer_buffer_size
  double steer_deadband = 1e-4;  // bang-bang steering: no motion inside this error (rad)

  double wheelbase() const { return lf + lr; }
  // Throws gtos::Error naming the field when a value is out of its physical range.
  void Validate(const std::string& where = "vehicle parameters") const;
};

// Loads a YAML mapping of the fields above (any subset; the rest keep the F1TENTH defaults).
// Unknown keys and non-numeric or invalid values are errors naming the key.
VehicleParams LoadVehicleParams(const std::filesystem::path& path);

// State order as the gym: [x, y, delta, v, psi, psi_dot, beta].
enum StateIndex { kX = 0, kY, kDelta, kV, kPsi, kPsiDot, kBeta, kStateDim };
using VehicleState = std::array<double, kStateDim>;
struct VehicleInput {
  double steer_velocity = 0.0;  // rad/s
  double accel = 0.0;           // m/s^2
};

// The gym's input constraints (applied inside every derivative evaluation).
double SteeringConstraint(double delta, double sv, const VehicleParams& p);
double AccelConstraint(double v, double a, const VehicleParams& p);

// State derivative (ST above kinematic_below, CoG kinematic below).
VehicleState Derivative(const VehicleState& x, const VehicleInput& u, const VehicleParams& p);

// One RK4 step with u held over the stages (constraints re-evaluated per stage), then the gym's
// single-correction yaw wrap into [0, 2pi).
void StepRk4(VehicleState* x, const VehicleInput& u, double dt, const VehicleParams& p);

// The gym's command conversion: bang-bang steering toward the (delayed) target angle and a
// P law on speed (kp = 10 a_max / v_max speeding up, 10 a_max / |v_min| braking; 2 instead of
// 10 when v <= 0). Outputs are unconstrained; the derivative constrains them.
VehicleInput CommandToInput(double steer_target, double speed_cmd, const VehicleState& x,
                            const VehicleParams& p);

// Steering delay line holding the last commands (fixed capacity, copyable).
struct SteerDelay {
  static constexpr int kCapacity = 8;
  std::array<double, kCapacity> buf{};
  int head = 0;
  // Pushes the new command and returns the one from `delay` steps ago (0 before that).
  double Push(double cmd, int delay) {
    if (delay <= 0) return cmd;
    const double out = buf[static_cast<std::size_t>((head + kCapacity - delay) % kCapacity)];
    buf[static_cast<std::size_t>(head)] = cmd;
    head = (head + 1) % kCapacity;
    return out;
  }
  bool operator==(const SteerDelay&) const = default;
};

}  // namespace gtos
