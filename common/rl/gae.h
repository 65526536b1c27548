// Generalized advantage estimation (Schulman et al. 2016) over a rollout of `steps` steps of
// `envs` environments, laid out [t * envs + e], as CleanRL computes it:
//   δ_t = r_t + γ · V_{t+1} · (1 − done_{t+1}) − V_t
//   A_t = δ_t + γ λ · (1 − done_{t+1}) · A_{t+1},     returns_t = A_t + V_t
// where done_t = 1 says that observation t is the first of a new episode (the previous step ended
// one: terminated or truncated), and after the last step V_T = next_value, done_T = next_done
// (the rollout's bootstrap). An episode cut by a time limit is not bootstrapped here; the rollout
// does that, when asked, by adding γ·V(final observation) to that step's reward. float math in
// CleanRL's order (torch float32 tensors).
#pragma once

#include <span>

namespace gtos::rl {

void ComputeGae(std::span<const float> rewards, std::span<const float> values, std::span<const float> dones,
                std::span<const float> next_value, std::span<const float> next_done, int steps, int envs, double gamma,
                double lambda, std::span<float> advantages, std::span<float> returns);

}  // namespace gtos::rl
