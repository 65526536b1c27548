// CartPole-v1 with gymnasium's classic-control dynamics (Barto, Sutton & Anderson 1983; the
// oracle of issue 15): cart mass 1.0 kg, pole mass 0.1 kg, pole half-length 0.5 m, force ±10 N,
// g = 9.8 m/s², explicit Euler with τ = 0.02 s (positions first, from the old velocities);
// the episode terminates when |x| > 2.4 m or |θ| > 12° (12·2π/360 rad) and is truncated at 500
// steps (the TimeLimit wrapper: truncated even when the last step also terminates). Reward 1
// for every step, the terminating one included. Reset: the four state variables uniform in
// [−0.05, 0.05). The state is double (numpy float64), the observation its float32 cast.
#pragma once

#include <array>

#include "common/core/random.h"
#include "common/rl/env.h"

namespace gtos::rl {

class CartPole final : public Env {
 public:
  static constexpr double kGravity = 9.8, kMassCart = 1.0, kMassPole = 0.1, kTotalMass = 1.1, kLength = 0.5,
                          kPoleMassLength = 0.05, kForce = 10.0, kTau = 0.02;
  static constexpr double kThetaThreshold = 12.0 * 2.0 * 3.14159265358979323846 / 360.0;
  static constexpr double kXThreshold = 2.4;
  static constexpr int kMaxSteps = 500;

  CartPole();
  int obs_dim() const override { return 4; }
  const ActionSpace& action_space() const override { return space_; }
  void Seed(std::uint64_t seed) override { rng_ = Rng(seed); }
  void Reset(std::span<float> obs) override;
  StepResult Step(int index, std::span<const float> values, std::span<float> obs) override;
  nlohmann::json Describe() const override;

  // [x, x_dot, theta, theta_dot]
  const std::array<double, 4>& state() const { return s_; }
  void SetState(const std::array<double, 4>& s, int steps = 0) {
    s_ = s;
    steps_ = steps;
  }
  int steps() const { return steps_; }

 private:
  ActionSpace space_;
  Rng rng_;
  std::array<double, 4> s_{};
  int steps_ = 0;
};

}  // namespace gtos::rl
