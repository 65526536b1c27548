// The environment interface of the PPO trainer (issue 15): gymnasium's reset/step contract for
// one environment, without wrappers; the trainer does autoreset, episode statistics and the
// CleanRL wrappers (observation and reward normalization) itself.
//
// Actions: a discrete environment takes an index in [0, n); a continuous one a vector of `dim`
// floats, already clipped by the trainer to the box [low, high] (CleanRL's ClipAction). Reset and
// Step write the observation (obs_dim floats) into the caller's buffer and allocate nothing.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gtos::rl {

struct ActionSpace {
  bool discrete = true;
  int n = 0;                       // discrete: number of actions
  std::vector<float> low, high;    // continuous: the box, one bound per dimension
  int dim() const { return discrete ? 1 : static_cast<int>(low.size()); }
  // Outputs of the policy head: logits (n) or the Gaussian mean (dim).
  int head_size() const { return discrete ? n : static_cast<int>(low.size()); }
};

struct StepResult {
  double reward = 0.0;
  bool terminated = false;  // the episode ended in the MDP (no bootstrap)
  bool truncated = false;   // cut by a time limit
};

class Env {
 public:
  virtual ~Env() = default;
  virtual int obs_dim() const = 0;
  virtual const ActionSpace& action_space() const = 0;
  // Starts an episode; the environment draws its randomness from its own generator, which
  // Seed() sets (gymnasium's reset(seed=...) once, then plain resets).
  virtual void Seed(std::uint64_t seed) = 0;
  virtual void Reset(std::span<float> obs) = 0;
  // index: the discrete action (ignored by continuous envs); values: the continuous action
  // (empty for discrete envs).
  virtual StepResult Step(int index, std::span<const float> values, std::span<float> obs) = 0;
  // What the policy file records about the environment (kind and parameters), so that a policy is
  // driven again on the observations and actions it was trained on.
  virtual nlohmann::json Describe() const = 0;
};

// Makes environment `index` of a vector of environments.
using EnvFactory = std::function<std::unique_ptr<Env>(int index)>;

}  // namespace gtos::rl
