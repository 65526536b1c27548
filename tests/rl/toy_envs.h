// Small environments for the PPO tests.
#pragma once

#include <algorithm>
#include <cmath>

#include "common/core/random.h"
#include "common/rl/env.h"

namespace gtos::rl::testing {

// A point on a line: obs (x, 1), action a ∈ [−1, 1] moves it by 0.1a, reward −x², truncated
// after 20 steps; starts uniform in [−1, 1]. The optimum walks to 0 (return ≈ −0.6 from |x| = 1,
// against ≈ −7 standing still).
class PointEnv final : public Env {
 public:
  PointEnv() {
    space_.discrete = false;
    space_.low = {-1.0f};
    space_.high = {1.0f};
  }
  int obs_dim() const override { return 2; }
  const ActionSpace& action_space() const override { return space_; }
  void Seed(std::uint64_t seed) override { rng_ = Rng(seed); }
  void Reset(std::span<float> obs) override {
    x_ = rng_.Uniform(-1.0, 1.0);
    t_ = 0;
    Obs(obs);
  }
  StepResult Step(int, std::span<const float> a, std::span<float> obs) override {
    x_ += 0.1 * std::clamp(static_cast<double>(a[0]), -1.0, 1.0);
    ++t_;
    Obs(obs);
    StepResult r;
    r.reward = -x_ * x_;
    r.truncated = t_ >= 20;
    return r;
  }
  nlohmann::json Describe() const override { return {{"env", "point"}}; }

 private:
  void Obs(std::span<float> obs) const {
    obs[0] = static_cast<float>(x_);
    obs[1] = 1.0f;
  }
  ActionSpace space_;
  Rng rng_;
  double x_ = 0.0;
  int t_ = 0;
};

// obs (t/10), two actions, reward 1, truncated after `limit` steps (never terminated).
class CounterEnv final : public Env {
 public:
  explicit CounterEnv(int limit) : limit_(limit) {
    space_.discrete = true;
    space_.n = 2;
  }
  int obs_dim() const override { return 1; }
  const ActionSpace& action_space() const override { return space_; }
  void Seed(std::uint64_t) override {}
  void Reset(std::span<float> obs) override {
    t_ = 0;
    obs[0] = 0.0f;
  }
  StepResult Step(int, std::span<const float>, std::span<float> obs) override {
    ++t_;
    obs[0] = static_cast<float>(t_) / 10.0f;
    StepResult r;
    r.reward = 1.0;
    r.truncated = t_ >= limit_;
    return r;
  }
  nlohmann::json Describe() const override { return {{"env", "counter"}}; }

 private:
  ActionSpace space_;
  int limit_;
  int t_ = 0;
};

}  // namespace gtos::rl::testing
