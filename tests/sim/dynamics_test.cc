#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>

#include "common/core/angles.h"
#include "common/core/error.h"
#include "common/sim/vehicle.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

// Full throttle from 1 m/s below v_switch: the P law saturates at a_max, so v = v0 + a t and
// x = v0 t + a t^2 / 2 exactly (RK4 integrates polynomials of degree <= 4 exactly).
TEST(DynamicsTest, StraightLineAtSaturatedAccelerationIsClosedForm) {
  const VehicleParams p;
  VehicleState x{};
  x[kV] = 1.0;
  const double dt = 0.01;
  for (int k = 1; k <= 50; ++k) {
    StepRk4(&x, CommandToInput(0.0, 20.0, x, p), dt, p);
    const double t = k * dt;
    ASSERT_NEAR(x[kV], 1.0 + p.a_max * t, 1e-12);
    ASSERT_NEAR(x[kX], 1.0 * t + 0.5 * p.a_max * t * t, 1e-12);
    ASSERT_EQ(x[kY], 0.0);
    ASSERT_EQ(x[kPsi], 0.0);
  }
}

// Below saturation the held P-law input makes v geometric: v_k = vc - (vc - v0)(1 - kp dt)^k.
TEST(DynamicsTest, SpeedApproachesTheCommandGeometrically) {
  const VehicleParams p;
  VehicleState x{};
  x[kV] = 5.0;
  const double vc = 5.5, kp = 10.0 * p.a_max / p.v_max, dt = 0.01;
  for (int k = 1; k <= 300; ++k) {
    StepRk4(&x, CommandToInput(0.0, vc, x, p), dt, p);
    ASSERT_NEAR(x[kV], vc - (vc - 5.0) * std::pow(1.0 - kp * dt, k), 1e-12) << k;
  }
}

// Constant steering at constant speed: the ST model settles on its steady state, the solution
// of the linear equations psi_ddot = 0, beta_dot = 0 (a = 0), and drives a circle of radius
// v / psi_dot.
TEST(DynamicsTest, ConstantSteerSettlesOnTheAnalyticSteadyStateCircle) {
  const VehicleParams p;
  const double v = 3.0, delta = 0.096;  // 3 x sv_max dt: reached exactly by bang-bang steering
  const double lf = p.lf, lr = p.lr, g = p.g, mu = p.mu, m = p.m, I = p.I;
  const double Ff = p.C_Sf * g * lr, Fr = p.C_Sr * g * lf;
  // psi_ddot: A00 r + A01 b + c0 delta = 0; beta_dot: A10 r + A11 b + c1 delta = 0.
  Eigen::Matrix2d A;
  Eigen::Vector2d c;
  A(0, 0) = -mu * m / (v * I * (lr + lf)) * (lf * lf * Ff + lr * lr * Fr);
  A(0, 1) = mu * m / (I * (lr + lf)) * (lr * Fr - lf * Ff);
  c(0) = mu * m / (I * (lr + lf)) * lf * Ff;
  A(1, 0) = mu / (v * v * (lr + lf)) * (Fr * lr - Ff * lf) - 1.0;
  A(1, 1) = -mu / (v * (lr + lf)) * (Fr + Ff);
  c(1) = mu / (v * (lr + lf)) * Ff;
  const Eigen::Vector2d rb = A.colPivHouseholderQr().solve(-c * delta);

  VehicleState x{};
  x[kV] = v;
  SteerDelay delay;
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  for (int k = 0; k < 3000; ++k) {
    const double target = delay.Push(delta, p.steer_delay_steps);
    StepRk4(&x, CommandToInput(target, v, x, p), 0.01, p);
    if (k > 1000) {
      xmin = std::min(xmin, x[kX]);
      xmax = std::max(xmax, x[kX]);
      ymin = std::min(ymin, x[kY]);
      ymax = std::max(ymax, x[kY]);
    }
  }
  EXPECT_NEAR(x[kDelta], delta, 1e-12);
  EXPECT_NEAR(x[kPsiDot], rb(0), 1e-9);
  EXPECT_NEAR(x[kBeta], rb(1), 1e-9);
  const double radius = v / rb(0);
  EXPECT_NEAR(0.5 * (xmax - xmin), radius, 0.01);
  EXPECT_NEAR(0.5 * (ymax - ymin), radius, 0.01);
}

// Below 0.5 m/s the kinematic model about the CoG drives a circle of radius
// lwb / (tan(delta) cos(beta)), beta = atan(tan(delta) lr / lwb).
TEST(DynamicsTest, LowSpeedKinematicCircle) {
  VehicleParams p;
  p.steer_delay_steps = 0;
  const double v = 0.3, delta = 0.32;
  VehicleState x{};
  x[kV] = v;
  x[kDelta] = delta;
  const double lwb0 = p.wheelbase();
  x[kBeta] = std::atan(std::tan(delta) * p.lr / lwb0);
  const double lwb = p.wheelbase();
  const double beta = std::atan(std::tan(delta) * p.lr / lwb);
  const double radius = lwb / (std::tan(delta) * std::cos(beta));
  // The circle's centre is to the left of the CoG velocity (heading psi + beta).
  const double cx = -radius * std::sin(beta), cy = radius * std::cos(beta);
  for (int k = 0; k < 2000; ++k) {
    StepRk4(&x, CommandToInput(delta, v, x, p), 0.01, p);
    ASSERT_NEAR(std::hypot(x[kX] - cx, x[kY] - cy), radius, 1e-6) << k;
  }
  EXPECT_NEAR(x[kBeta], beta, 1e-12);
}

// Steering left and right mirror each other: (x, y, delta, v, psi, psi_dot, beta) ->
// (x, -y, -delta, v, -psi, -psi_dot, -beta); exactly but for the position's last bits.
TEST(DynamicsTest, LeftAndRightSteeringAreMirrorImages) {
  const VehicleParams p;
  VehicleState a{}, b{};
  a[kV] = b[kV] = 2.0;
  SteerDelay da, db;
  for (int k = 0; k < 800; ++k) {
    const double steer = 0.3 * std::sin(0.01 * k * 3.0) + 0.1;
    const double speed = 4.0 + 2.0 * std::sin(0.01 * k);
    StepRk4(&a, CommandToInput(da.Push(steer, 2), speed, a, p), 0.01, p);
    StepRk4(&b, CommandToInput(db.Push(-steer, 2), speed, b, p), 0.01, p);
    // Position goes through sin/cos of the wrapped yaw (2pi - psi for the mirror): last bits only.
    ASSERT_NEAR(a[kX], b[kX], 1e-9) << k;
    ASSERT_NEAR(a[kY], -b[kY], 1e-9) << k;
    ASSERT_EQ(a[kDelta], -b[kDelta]) << k;
    ASSERT_EQ(a[kV], b[kV]) << k;
    ASSERT_NEAR(WrapToPi(a[kPsi] + b[kPsi]), 0.0, 1e-9) << k;  // wraps at different steps
    ASSERT_EQ(a[kPsiDot], -b[kPsiDot]) << k;
    ASSERT_EQ(a[kBeta], -b[kBeta]) << k;
  }
}

TEST(DynamicsTest, ParameterFilesAreValidated) {
  const auto dir = testing::MakeTempDir("veh");
  auto write = [&](const std::string& text) {
    const auto p = dir / "v.yaml";
    std::ofstream(p) << text;
    return p;
  };
  auto err = [&](const std::string& text) {
    try {
      LoadVehicleParams(write(text));
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_DOUBLE_EQ(LoadVehicleParams(write("mu: 0.9\nsteer_delay_steps: 0\n")).mu, 0.9);
  EXPECT_NE(err("mass: 3\n").find("unknown key 'mass'"), std::string::npos);
  EXPECT_NE(err("m: heavy\n").find("'m' must be a number"), std::string::npos);
  EXPECT_NE(err("m: -1\n").find("'m' must be > 0"), std::string::npos);
  EXPECT_NE(err("v_min: 1\n").find("'v_min' must be < 0"), std::string::npos);
  EXPECT_NE(err("m: [1\n").find("malformed YAML"), std::string::npos);
}

}  // namespace
}  // namespace gtos
