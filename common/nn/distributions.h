// Log-probabilities and entropies of the two action distributions of a PPO policy, with their
// gradients, templated on the scalar (float for training, double for the gradient checks):
//  * a diagonal Gaussian N(mean, diag(σ²)), σ = exp(log_std) (torch.distributions.Normal, the
//    per-dimension terms summed as CleanRL's ppo_continuous_action.py does);
//  * a categorical over logits (torch.distributions.Categorical(logits=...)).
// Header-only: a few flops per action dimension, inlined into the PPO loss loop.
#pragma once

#include <cmath>
#include <numbers>

namespace gtos::nn {

// ½ log(2π).
inline constexpr double kHalfLog2Pi = 0.91893853320467274178;

// log N(a; mean, σ²) summed over k dimensions: Σ −(a − μ)²/(2σ²) − log σ − ½ log 2π.
template <class S>
S GaussianLogProb(const S* a, const S* mean, const S* log_std, int k) {
  S total = S(0);
  for (int i = 0; i < k; ++i) {
    const S var = std::exp(S(2) * log_std[i]);
    const S e = a[i] - mean[i];
    total += -(e * e) / (S(2) * var) - log_std[i] - S(kHalfLog2Pi);
  }
  return total;
}

// ∂ log p / ∂ mean_i = (a − μ)/σ², ∂ log p / ∂ log_std_i = (a − μ)²/σ² − 1, each times g and
// added into d_mean and d_log_std.
template <class S>
void GaussianLogProbGrad(const S* a, const S* mean, const S* log_std, int k, S g, S* d_mean, S* d_log_std) {
  for (int i = 0; i < k; ++i) {
    const S inv_var = std::exp(S(-2) * log_std[i]);
    const S e = a[i] - mean[i];
    d_mean[i] += g * (e * inv_var);
    d_log_std[i] += g * (e * e * inv_var - S(1));
  }
}

// Entropy Σ ½ + ½ log 2π + log σ_i; its gradient is 1 for every log_std_i.
template <class S>
S GaussianEntropy(const S* log_std, int k) {
  S total = S(0);
  for (int i = 0; i < k; ++i) total += S(0.5 + kHalfLog2Pi) + log_std[i];
  return total;
}

// log softmax of n logits (max-shifted): out_i = z_i − max − log Σ exp(z_j − max).
template <class S>
void LogSoftmax(const S* logits, int n, S* out) {
  S m = logits[0];
  for (int i = 1; i < n; ++i) m = logits[i] > m ? logits[i] : m;
  S sum = S(0);
  for (int i = 0; i < n; ++i) sum += std::exp(logits[i] - m);
  const S lse = m + std::log(sum);
  for (int i = 0; i < n; ++i) out[i] = logits[i] - lse;
}

// Entropy −Σ p_i log p_i of the distribution with log-probabilities log_p.
template <class S>
S CategoricalEntropy(const S* log_p, int n) {
  S h = S(0);
  for (int i = 0; i < n; ++i) h -= std::exp(log_p[i]) * log_p[i];
  return h;
}

// Adds ∂/∂z of [g_logp · log p_action + g_entropy · H] to d_logits (z the logits, log_p their
// log softmax, h = the entropy): ∂ log p_a / ∂z_i = [i = a] − p_i, ∂H/∂z_i = −p_i (log p_i + H).
template <class S>
void CategoricalGrad(const S* log_p, int n, int action, S g_logp, S g_entropy, S h, S* d_logits) {
  for (int i = 0; i < n; ++i) {
    const S p = std::exp(log_p[i]);
    d_logits[i] += g_logp * ((i == action ? S(1) : S(0)) - p) + g_entropy * (-p * (log_p[i] + h));
  }
}

}  // namespace gtos::nn
