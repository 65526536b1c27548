// Proximal policy optimization (Schulman et al. 2017) as CleanRL implements it (ppo.py for
// discrete actions, ppo_continuous_action.py for continuous ones), on common/nn:
//   for iteration = 1..total_steps / (envs · env_steps):
//     lr ← (1 − (iteration − 1)/iterations) · lr0                      (anneal_lr)
//     roll out env_steps steps of every env with the current policy (autoreset)
//     GAE(γ, λ) with the bootstrap value of the last observation
//     update_epochs times: shuffle the batch; for each of num_minibatches minibatches:
//       normalize the minibatch's advantages (mean, unbiased std + 1e-8), the clipped surrogate +
//       value loss (clipped) − entropy (ppo_loss.h), the gradient, its global norm clipped to
//       max_grad_norm, one Adam step (β 0.9/0.999, ε 1e-5)
//     (target_kl > 0: stop the epochs once an epoch's last approx-KL exceeds it)
//
// Parallelism and reproducibility: every environment has its own copy of the acting state
// (observation buffer, network workspaces, generator, normalizers) and rolls out its env_steps
// alone, so the rollouts of the envs run in parallel on `threads` threads with no sharing. Each
// minibatch is cut into `update_slices` contiguous parts whose gradients go into their own
// buffers and are added in part order. Results are therefore a function of (config, seed) and do
// not depend on `threads` (tested bitwise for 1 and 2 threads), on one machine and build.
//
// Generators: init DeriveSeed(seed, 1), shuffling DeriveSeed(seed, 2), env i's resets
// Env::Seed(DeriveSeed(seed, 1000 + i)), env i's action draws DeriveSeed(seed, 2000 + i).
//
// Allocation: the trainer allocates its buffers when built; Collect() and Update() allocate
// nothing (tested by counting malloc and operator new).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "common/nn/adam.h"
#include "common/nn/slice_workers.h"
#include "common/rl/env.h"
#include "common/rl/policy.h"
#include "common/rl/ppo_loss.h"
#include "common/rl/running_stats.h"

namespace gtos::rl {

struct PpoConfig {
  std::int64_t total_steps = 500000;  // --steps
  int num_envs = 4;                   // --envs
  int num_steps = 128;                // --env-steps: steps per env between updates
  double lr = 2.5e-4;                 // --lr
  bool anneal_lr = true;
  double gamma = 0.99;                // --gamma
  double gae_lambda = 0.95;           // --gae-lambda
  int num_minibatches = 4;            // --minibatches
  int update_epochs = 4;              // --epochs
  bool norm_adv = true;
  double clip_coef = 0.2;             // --clip
  bool clip_vloss = true;
  double ent_coef = 0.01;             // --ent-coef
  double vf_coef = 0.5;               // --vf-coef
  double max_grad_norm = 0.5;         // --max-grad-norm
  double target_kl = 0.0;             // --target-kl; 0: none (CleanRL's None)
  double adam_eps = 1e-5;
  std::vector<int> hidden{64, 64};    // --hidden
  // CleanRL ppo_continuous_action.py's wrappers (off in ppo.py).
  bool norm_obs = false;
  bool norm_reward = false;
  double obs_clip = 10.0, reward_clip = 10.0;
  // Add γ·V(final observation) to the reward of a step whose episode was truncated by a time
  // limit (CleanRL does not: off).
  bool bootstrap_truncation = false;
  std::uint64_t seed = 1;             // --seed
  int threads = 2;                    // --threads (results do not depend on it)
  int update_slices = 2;              // parts of each minibatch (results depend on it)

  std::int64_t batch_size() const { return static_cast<std::int64_t>(num_envs) * num_steps; }
  std::int64_t minibatch_size() const { return batch_size() / num_minibatches; }
  int num_iterations() const { return static_cast<int>(total_steps / batch_size()); }
  // gtos::Error naming the flag when a value is out of range or the batch does not split.
  void Validate() const;
  nlohmann::json ToJson() const;

  // CleanRL ppo.py's defaults (CartPole-v1: 4 envs x 128 steps, 500k steps, lr 2.5e-4, 4 epochs,
  // 4 minibatches, entropy 0.01).
  static PpoConfig CleanRlDiscrete();
  // CleanRL ppo_continuous_action.py's defaults (1 env x 2048 steps, 1M steps, lr 3e-4, 10
  // epochs, 32 minibatches, entropy 0, observation and reward normalization).
  static PpoConfig CleanRlContinuous();
  // The paper's settings for the racing env (issue 15): 1M steps, 7,000 steps between updates
  // (7 envs x 1000 steps), γ 0.99, λ 0.95, clip 0.2, vf 0.5, max grad norm 0.5; continuous: lr
  // 3e-4, 10 epochs, entropy 0 and CleanRL's continuous wrappers; discrete: lr 2.5e-4, 4 epochs,
  // entropy 0.01. Minibatches: CleanRL's count where it divides 7,000 (discrete: 4 of 1,750),
  // else the nearest divisor (continuous: 35 of 200 for CleanRL's 32).
  static PpoConfig PaperRacing(bool continuous);
};

struct EpisodeRecord {
  std::int64_t global_step = 0;  // CleanRL's global_step when the episode ended
  double ret = 0.0;              // undiscounted, raw rewards
  int length = 0;
  int env = 0;
};

struct IterationStats {
  int iteration = 0;
  std::int64_t global_step = 0;
  double lr = 0.0;
  // Means over the iteration's minibatches.
  double pg_loss = 0.0, v_loss = 0.0, entropy = 0.0, approx_kl = 0.0, old_approx_kl = 0.0, clipfrac = 0.0;
  double grad_norm = 0.0;  // before clipping
  double explained_variance = 0.0;
  int epochs_run = 0;
  double rollout_s = 0.0, update_s = 0.0;
};

class PpoTrainer {
 public:
  PpoTrainer(const PpoConfig& config, const EnvFactory& make_env);
  ~PpoTrainer();
  PpoTrainer(const PpoTrainer&) = delete;
  PpoTrainer& operator=(const PpoTrainer&) = delete;

  const PpoConfig& config() const { return config_; }
  const PolicyShape& shape() const { return shape_; }
  const PolicyLayout& layout() const { return layout_; }
  int iteration() const { return iteration_; }  // completed iterations
  bool done() const { return iteration_ >= config_.num_iterations(); }
  std::int64_t global_step() const { return global_step_; }

  // One iteration: lr, Collect, Advantages, Update; the episodes that ended are appended to
  // episodes().
  IterationStats Iterate();
  // The parts of Iterate (public for the allocation and determinism tests).
  void Collect();
  void Advantages();
  void Update(double lr, IterationStats* stats);

  const std::vector<EpisodeRecord>& episodes() const { return episodes_; }
  Eigen::VectorXf& params() { return params_; }
  const Eigen::VectorXf& params() const { return params_; }
  // The current policy with the observation statistics of all envs merged (env order).
  PolicyModel Snapshot() const;
  Env& env(int i);

  // Rollout buffers, [t * envs + e] (tests).
  const std::vector<float>& rewards() const { return rewards_; }
  const std::vector<float>& values() const { return values_; }
  const std::vector<float>& advantages() const { return adv_; }

 private:
  struct EnvSlot;
  struct Slice;
  void CollectEnv(int e);
  void UpdateSlice(int s, const int* idx, int count, double inv_m, float adv_mean, float adv_inv_std);

  PpoConfig config_;
  PolicyShape shape_;
  PolicyLayout layout_;
  ActionSpace space_;
  nlohmann::json env_description_;
  Eigen::VectorXf params_, grad_;
  nn::Adam adam_;
  Rng shuffle_rng_;
  std::vector<std::unique_ptr<EnvSlot>> envs_;
  std::vector<std::unique_ptr<Slice>> slices_;
  std::unique_ptr<nn::SliceWorkers> workers_;
  // Rollout buffers.
  nn::Matrix<float> obs_;      // (obs_dim x N)
  nn::Matrix<float> actions_;  // continuous: (dim x N)
  std::vector<int> action_index_;
  std::vector<float> logp_, values_, rewards_, dones_, adv_, returns_;
  std::vector<float> next_value_, next_done_;
  std::vector<int> perm_;
  std::vector<EpisodeRecord> episodes_;
  int iteration_ = 0;
  std::int64_t global_step_ = 0;
  // The current update's accumulators (summed over minibatches).
  double sum_pg_ = 0, sum_v_ = 0, sum_ent_ = 0, sum_kl_ = 0, sum_old_kl_ = 0, sum_clip_ = 0, sum_gn_ = 0;
  double epoch_kl_sum_ = 0;
  int epoch_kl_count_ = 0;
};

// Trains to the end, calling on_iteration after each iteration (may be empty).
using IterationCallback = std::function<void(const PpoTrainer&, const IterationStats&)>;
void TrainPpo(PpoTrainer* trainer, const IterationCallback& on_iteration);

}  // namespace gtos::rl
