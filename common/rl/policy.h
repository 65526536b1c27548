// A PPO actor-critic as CleanRL builds it: two separate MLPs on the observation, each with the
// same hidden layers (64-64 tanh by default), the actor ending in the policy head (logits of a
// categorical, or the mean of a diagonal Gaussian), the critic in one value; a continuous policy
// also has a learned state-independent log-std vector (initialized to 0). Orthogonal init with
// gains √2 (hidden layers), 0.01 (actor head) and 1 (critic head), biases 0.
//
// All parameters live in one flat float vector [actor | critic | log_std], each block starting
// on a multiple of 16 floats (PolicyLayout), so that one Adam and one gradient-norm clip treat
// them as torch treats agent.parameters().
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "common/core/random.h"
#include "common/nn/mlp.h"

namespace gtos::rl {

enum class PolicyKind : std::uint32_t { kDiscrete = 0, kContinuous = 1 };
const char* PolicyKindName(PolicyKind k);

// The networks' shapes.
struct PolicyShape {
  PolicyKind kind = PolicyKind::kDiscrete;
  int obs_dim = 4;
  int head = 2;  // discrete: number of actions; continuous: action dimension
  std::vector<int> hidden{64, 64};
  nn::Activation activation = nn::Activation::kTanh;

  nn::MlpSpec actor() const;
  nn::MlpSpec critic() const;
  void Validate() const;  // gtos::Error on an empty or out-of-range shape
  bool operator==(const PolicyShape&) const = default;
};

class PolicyLayout {
 public:
  explicit PolicyLayout(const PolicyShape& shape);
  const nn::MlpSpec& actor_spec() const { return actor_spec_; }
  const nn::MlpSpec& critic_spec() const { return critic_spec_; }
  const nn::ParamLayout& actor() const { return actor_; }
  const nn::ParamLayout& critic() const { return critic_; }
  Eigen::Index actor_offset() const { return 0; }
  Eigen::Index critic_offset() const { return critic_off_; }
  Eigen::Index log_std_offset() const { return log_std_off_; }  // continuous only (size head)
  Eigen::Index size() const { return size_; }

 private:
  nn::MlpSpec actor_spec_, critic_spec_;
  nn::ParamLayout actor_, critic_;
  Eigen::Index critic_off_ = 0, log_std_off_ = 0, size_ = 0;
};

// CleanRL's init from rng: actor layers, then critic layers (orthogonal, see above), log_std 0.
void InitPolicyParams(const PolicyShape& shape, const PolicyLayout& layout, Rng* rng, std::span<float> params);

// A trained policy with what it needs to act: the frozen observation normalization (when it was
// trained with one), the action box, and the environment it was trained on.
struct PolicyModel {
  PolicyShape shape;
  Eigen::VectorXf params;  // PolicyLayout(shape).size(), padding 0
  bool normalize_obs = false;
  Eigen::VectorXf obs_mean, obs_scale;  // obs_dim each when normalize_obs (scale = √(var + 1e-8))
  float obs_clip = 10.0f;
  std::vector<float> action_low, action_high;  // continuous: the clip box
  nlohmann::json env;       // Env::Describe() of the training environment
  nlohmann::json training;  // the training configuration and outcome (informative)
  bool operator==(const PolicyModel& o) const;
};

// Inference: the trained policy on raw observations, preallocated; allocates nothing per call.
class PolicyRunner {
 public:
  explicit PolicyRunner(const PolicyModel& model);
  // The action for a raw observation: deterministic = the mode (argmax of the logits, or the
  // Gaussian mean), else a draw from rng. Discrete: *index; continuous: values (head floats),
  // clipped to the action box.
  void Act(std::span<const float> raw_obs, bool deterministic, Rng* rng, int* index, std::span<float> values);
  float Value(std::span<const float> raw_obs);
  const PolicyModel& model() const { return model_; }
  // The last Act's head output (logits or mean) for inspection.
  std::span<const float> last_head() const;

 private:
  void Normalize(std::span<const float> raw_obs);
  PolicyModel model_;
  PolicyLayout layout_;
  nn::Matrix<float> x_;
  nn::Workspace<float> wa_, wc_;
  std::vector<float> scratch_;
};

// Draws an action from the head output (logits or mean; log_std for a Gaussian) with rng, or its
// mode when rng is null; returns the draw's log-probability. Continuous: values gets the
// unclipped draw (head floats). Shared by the trainer's rollouts and PolicyRunner.
float SampleAction(PolicyKind kind, const float* head, const float* log_std, int n, Rng* rng, int* index,
                   float* values, float* scratch);

}  // namespace gtos::rl
