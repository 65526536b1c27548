#include "common/sim/vehicle.h"

#include <cmath>
#include <functional>
#include <map>

#include "common/core/angles.h"
#include "common/core/csv.h"
#include "common/core/error.h"
#include "common/core/strict_yaml.h"

namespace gtos {

void VehicleParams::Validate(const std::string& where) const {
  auto positive = [&](double v, const char* key) {
    if (!(v > 0.0) || !std::isfinite(v)) throw Error(where + ": '" + key + "' must be > 0");
  };
  positive(mu, "mu");
  positive(C_Sf, "C_Sf");
  positive(C_Sr, "C_Sr");
  positive(lf, "lf");
  positive(lr, "lr");
  positive(m, "m");
  positive(I, "I");
  positive(a_max, "a_max");
  positive(width, "width");
  positive(length, "length");
  positive(g, "g");
  positive(v_switch, "v_switch");
  positive(v_max, "v_max");
  positive(sv_max, "sv_max");
  positive(s_max, "s_max");
  if (!(h >= 0.0)) throw Error(where + ": 'h' must be >= 0");
  if (!(s_min < 0.0)) throw Error(where + ": 's_min' must be < 0");
  if (!(sv_min < 0.0)) throw Error(where + ": 'sv_min' must be < 0");
  if (!(v_min < 0.0)) throw Error(where + ": 'v_min' must be < 0 (the P law divides by it)");
  if (!(kinematic_below >= 0.0)) throw Error(where + ": 'kinematic_below' must be >= 0");
  if (steer_delay_steps < 0 || steer_delay_steps >= SteerDelay::kCapacity) {
    throw Error(where + ": 'steer_delay_steps' must be in [0, " +
                std::to_string(SteerDelay::kCapacity - 1) + "]");
  }
  if (!(steer_deadband >= 0.0)) throw Error(where + ": 'steer_deadband' must be >= 0");
}

VehicleParams LoadVehicleParams(const std::filesystem::path& path) {
  const std::string file = path.string();
  // Strict YAML (common/core/strict_yaml.h): a regular file, one document, unique plain keys.
  const yaml::Document doc = yaml::Load(path, "vehicle parameter file");
  VehicleParams p;
  if (doc.root.IsNull()) return p;
  if (!doc.root.IsMap()) throw Error(file + ": expected a mapping of vehicle parameters");
  const std::map<std::string, double*> fields = {
      {"mu", &p.mu},         {"C_Sf", &p.C_Sf},     {"C_Sr", &p.C_Sr},     {"lf", &p.lf},
      {"lr", &p.lr},         {"h", &p.h},           {"m", &p.m},           {"I", &p.I},
      {"s_min", &p.s_min},   {"s_max", &p.s_max},   {"sv_min", &p.sv_min}, {"sv_max", &p.sv_max},
      {"v_switch", &p.v_switch}, {"a_max", &p.a_max}, {"v_min", &p.v_min}, {"v_max", &p.v_max},
      {"width", &p.width},   {"length", &p.length}, {"g", &p.g},
      {"kinematic_below", &p.kinematic_below}, {"steer_deadband", &p.steer_deadband}};
  auto got = [](const YAML::Node& v) {
    return v.IsScalar() ? std::string("'").append(yaml::Quote(v.Scalar())).append("'") : std::string("a list or mapping");
  };
  for (const auto& [key, value] : yaml::Entries(doc.root, file)) {
    if (key == "steer_delay_steps") {
      try {
        p.steer_delay_steps = yaml::Integer(value, file + ": 'steer_delay_steps'");
      } catch (const Error&) {
        throw Error(file + ": 'steer_delay_steps' must be an integer, got " + got(value));
      }
      continue;
    }
    auto it = fields.find(key);
    if (it == fields.end()) {
      std::string known;
      for (const auto& f : fields) known += (known.empty() ? "" : ", ") + f.first;
      throw Error(file + ": unknown key '" + yaml::Quote(key) + "' (known: " + known + ", steer_delay_steps)");
    }
    double x = 0.0;
    if (!value.IsScalar() || !ParseDouble(value.Scalar(), &x) || !std::isfinite(x)) {
      throw Error(file + ": '" + key + "' must be a number, got " + got(value));
    }
    *it->second = x;
  }
  p.Validate(file);
  return p;
}

double SteeringConstraint(double delta, double sv, const VehicleParams& p) {
  if ((delta <= p.s_min && sv <= 0.0) || (delta >= p.s_max && sv >= 0.0)) return 0.0;
  if (sv <= p.sv_min) return p.sv_min;
  if (sv >= p.sv_max) return p.sv_max;
  return sv;
}

double AccelConstraint(double v, double a, const VehicleParams& p) {
  const double pos_limit = v > p.v_switch ? p.a_max * p.v_switch / v : p.a_max;
  if ((v <= p.v_min && a <= 0.0) || (v >= p.v_max && a >= 0.0)) return 0.0;
  if (a <= -p.a_max) return -p.a_max;
  if (a >= pos_limit) return pos_limit;
  return a;
}

VehicleState Derivative(const VehicleState& x, const VehicleInput& u_raw, const VehicleParams& p) {
  const double sv = SteeringConstraint(x[kDelta], u_raw.steer_velocity, p);
  const double a = AccelConstraint(x[kV], u_raw.accel, p);
  const double delta = x[kDelta], v = x[kV], psi = x[kPsi], r = x[kPsiDot], beta = x[kBeta];
  const double lf = p.lf, lr = p.lr, h = p.h, g = p.g, mu = p.mu, m = p.m, I = p.I;
  const double C_Sf = p.C_Sf, C_Sr = p.C_Sr;
  VehicleState f;
  if (std::fabs(v) < p.kinematic_below) {
    // Kinematic single-track model about the centre of gravity (gym v1.0, PR #86).
    const double lwb = lf + lr;
    const double tan_d = std::tan(delta);
    const double cos_d = std::cos(delta);
    const double beta_k = std::atan(tan_d * lr / lwb);
    const double tr = tan_d * lr / lwb;
    const double beta_dot = 1.0 / (1.0 + tr * tr) * lr / (lwb * cos_d * cos_d) * sv;
    f[kX] = v * std::cos(psi + beta_k);
    f[kY] = v * std::sin(psi + beta_k);
    f[kDelta] = sv;
    f[kV] = a;
    f[kPsi] = v * std::cos(beta_k) * tan_d / lwb;
    f[kPsiDot] = 1.0 / lwb *
                 (a * std::cos(beta_k) * tan_d - v * std::sin(beta_k) * tan_d * beta_dot +
                  v * std::cos(beta_k) * sv / (cos_d * cos_d));
    f[kBeta] = beta_dot;
    return f;
  }
  // CommonRoad single-track model with linear tyres and load transfer (gym layout).
  const double front = g * lr - a * h;
  const double rear = g * lf + a * h;
  f[kX] = v * std::cos(beta + psi);
  f[kY] = v * std::sin(beta + psi);
  f[kDelta] = sv;
  f[kV] = a;
  f[kPsi] = r;
  f[kPsiDot] = -mu * m / (v * I * (lr + lf)) * (lf * lf * C_Sf * front + lr * lr * C_Sr * rear) * r +
               mu * m / (I * (lr + lf)) * (lr * C_Sr * rear - lf * C_Sf * front) * beta +
               mu * m / (I * (lr + lf)) * lf * C_Sf * front * delta;
  f[kBeta] = (mu / (v * v * (lr + lf)) * (C_Sr * rear * lr - C_Sf * front * lf) - 1.0) * r -
             mu / (v * (lr + lf)) * (C_Sr * rear + C_Sf * front) * beta +
             mu / (v * (lr + lf)) * (C_Sf * front) * delta;
  return f;
}

void StepRk4(VehicleState* state, const VehicleInput& u, double dt, const VehicleParams& p) {
  VehicleState& x = *state;
  const VehicleState k1 = Derivative(x, u, p);
  VehicleState s;
  for (int i = 0; i < kStateDim; ++i) s[i] = x[i] + dt * (k1[i] / 2.0);
  const VehicleState k2 = Derivative(s, u, p);
  for (int i = 0; i < kStateDim; ++i) s[i] = x[i] + dt * (k2[i] / 2.0);
  const VehicleState k3 = Derivative(s, u, p);
  for (int i = 0; i < kStateDim; ++i) s[i] = x[i] + dt * k3[i];
  const VehicleState k4 = Derivative(s, u, p);
  const double w = dt * (1.0 / 6.0);
  for (int i = 0; i < kStateDim; ++i) x[i] = x[i] + w * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  if (x[kPsi] > kTwoPi) {
    x[kPsi] -= kTwoPi;
  } else if (x[kPsi] < 0.0) {
    x[kPsi] += kTwoPi;
  }
}

VehicleInput CommandToInput(double steer_target, double speed_cmd, const VehicleState& x,
                            const VehicleParams& p) {
  VehicleInput u;
  const double steer_diff = steer_target - x[kDelta];
  if (std::fabs(steer_diff) > p.steer_deadband) {
    u.steer_velocity = (steer_diff / std::fabs(steer_diff)) * p.sv_max;
  }
  const double vel_diff = speed_cmd - x[kV];
  double kp;
  if (x[kV] > 0.0) {
    kp = vel_diff > 0.0 ? 10.0 * p.a_max / p.v_max : 10.0 * p.a_max / (-p.v_min);
  } else {
    kp = vel_diff > 0.0 ? 2.0 * p.a_max / p.v_max : 2.0 * p.a_max / (-p.v_min);
  }
  u.accel = kp * vel_diff;
  return u;
}

}  // namespace gtos
