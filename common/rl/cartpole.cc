#include "common/rl/cartpole.h"

#include <cmath>

#include "common/core/error.h"

namespace gtos::rl {

CartPole::CartPole() {
  space_.discrete = true;
  space_.n = 2;
}

void CartPole::Reset(std::span<float> obs) {
  GTOS_CHECK(obs.size() == 4, "CartPole observation has 4 entries");
  for (double& v : s_) v = rng_.Uniform(-0.05, 0.05);
  steps_ = 0;
  for (int i = 0; i < 4; ++i) obs[static_cast<std::size_t>(i)] = static_cast<float>(s_[static_cast<std::size_t>(i)]);
}

StepResult CartPole::Step(int index, std::span<const float> /*values*/, std::span<float> obs) {
  GTOS_CHECK(index == 0 || index == 1, "CartPole action must be 0 or 1");
  GTOS_CHECK(obs.size() == 4, "CartPole observation has 4 entries");
  auto [x, x_dot, theta, theta_dot] = s_;
  const double force = index == 1 ? kForce : -kForce;
  const double c = std::cos(theta), s = std::sin(theta);
  const double temp = (force + kPoleMassLength * (theta_dot * theta_dot) * s) / kTotalMass;
  const double theta_acc = (kGravity * s - c * temp) / (kLength * (4.0 / 3.0 - kMassPole * (c * c) / kTotalMass));
  const double x_acc = temp - kPoleMassLength * theta_acc * c / kTotalMass;
  x = x + kTau * x_dot;
  x_dot = x_dot + kTau * x_acc;
  theta = theta + kTau * theta_dot;
  theta_dot = theta_dot + kTau * theta_acc;
  s_ = {x, x_dot, theta, theta_dot};
  ++steps_;
  StepResult r;
  r.reward = 1.0;
  r.terminated = x < -kXThreshold || x > kXThreshold || theta < -kThetaThreshold || theta > kThetaThreshold;
  r.truncated = steps_ >= kMaxSteps;
  for (int i = 0; i < 4; ++i) obs[static_cast<std::size_t>(i)] = static_cast<float>(s_[static_cast<std::size_t>(i)]);
  return r;
}

nlohmann::json CartPole::Describe() const { return {{"env", "cartpole"}, {"version", "CartPole-v1"}}; }

}  // namespace gtos::rl
