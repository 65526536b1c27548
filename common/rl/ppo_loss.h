// PPO's per-sample loss (Schulman et al. 2017, CleanRL's ppo.py / ppo_continuous_action.py) and
// its gradient with respect to the networks' outputs, templated on the scalar (float for
// training, double for the finite-difference tests). A minibatch of M samples has the loss
//   L = w Σ_j [ pg_j − c_ent · H_j + c_vf · v_j ],  w = 1/M, with
//   ratio_j = exp(log π(a_j|s_j) − log π_old(a_j|s_j)),
//   pg_j    = max(−A_j · ratio_j, −A_j · clip(ratio_j, 1 − ε, 1 + ε))      (clipped surrogate)
//   v_j     = ½ max((V_j − R_j)², (V_old,j + clip(V_j − V_old,j, −ε, ε) − R_j)²)   (clip_vloss)
//             or ½ (V_j − R_j)²
//   H_j     the entropy of π(·|s_j),
// A_j the (normalized) advantage, R_j the return. Derivatives follow torch's autograd: max()
// sends the gradient to the larger argument and half to each on a tie, clamp() passes it where
// the argument lies inside [lo, hi] (bounds included).
#pragma once

#include <cmath>

#include "common/nn/distributions.h"

namespace gtos::rl {

// Largest continuous action dimension (stack buffers in the loss).
inline constexpr int kMaxActionDim = 16;

struct PpoLossCoefs {
  double clip_coef = 0.2;
  double vf_coef = 0.5;
  double ent_coef = 0.01;
  bool clip_vloss = true;
};

// One sample's terms (pg_j, v_j, H_j as above) and the diagnostics CleanRL logs.
struct SampleTerms {
  double pg = 0.0, v = 0.0, entropy = 0.0;
  double logratio = 0.0, ratio = 1.0;
};

namespace detail {

// ∂max(a, b)/∂a and ∂max(a, b)/∂b, torch's convention.
template <class S>
void MaxGrads(S a, S b, S* ga, S* gb) {
  *ga = a > b ? S(1) : (a == b ? S(0.5) : S(0));
  *gb = b > a ? S(1) : (a == b ? S(0.5) : S(0));
}

// pg_j and ∂pg_j/∂log π for the given new and old log-probabilities.
template <class S>
S Surrogate(S logp, S old_logp, S adv, double clip_coef, S* d_logp, SampleTerms* t) {
  const S logratio = logp - old_logp;
  const S ratio = std::exp(logratio);
  const S lo = S(1.0 - clip_coef), hi = S(1.0 + clip_coef);
  const S clipped = ratio < lo ? lo : (ratio > hi ? hi : ratio);
  const S pg1 = -adv * ratio, pg2 = -adv * clipped;
  S g1, g2;
  MaxGrads(pg1, pg2, &g1, &g2);
  const S inside = (ratio >= lo && ratio <= hi) ? S(1) : S(0);
  *d_logp = (g1 * -adv + g2 * -adv * inside) * ratio;
  t->logratio = static_cast<double>(logratio);
  t->ratio = static_cast<double>(ratio);
  const S pg = pg1 > pg2 ? pg1 : pg2;
  t->pg = static_cast<double>(pg);
  return pg;
}

// v_j and ∂v_j/∂V.
template <class S>
S ValueTerm(S value, S ret, S old_value, const PpoLossCoefs& c, S* d_value) {
  if (!c.clip_vloss) {
    const S e = value - ret;
    *d_value = e;
    return S(0.5) * e * e;
  }
  const S eps = S(c.clip_coef);
  const S diff = value - old_value;
  const S cdiff = diff < -eps ? -eps : (diff > eps ? eps : diff);
  const S vc = old_value + cdiff;
  const S lu = (value - ret) * (value - ret), lc = (vc - ret) * (vc - ret);
  S g1, g2;
  MaxGrads(lu, lc, &g1, &g2);
  const S inside = (diff >= -eps && diff <= eps) ? S(1) : S(0);
  *d_value = S(0.5) * (g1 * S(2) * (value - ret) + g2 * S(2) * (vc - ret) * inside);
  return S(0.5) * (lu > lc ? lu : lc);
}

}  // namespace detail

// Discrete (categorical) policy. On entry logits[0..n) and *value are the networks' outputs; on
// return they hold w · ∂L_j/∂logits and w · ∂L_j/∂V. scratch: n scalars.
template <class S>
SampleTerms DiscreteSampleLoss(S* logits, int n, int action, S old_logp, S adv, S* value, S ret, S old_value,
                               const PpoLossCoefs& c, S w, S* scratch) {
  SampleTerms t;
  nn::LogSoftmax(logits, n, scratch);
  const S h = nn::CategoricalEntropy(scratch, n);
  t.entropy = static_cast<double>(h);
  S d_logp;
  detail::Surrogate(scratch[action], old_logp, adv, c.clip_coef, &d_logp, &t);
  for (int i = 0; i < n; ++i) logits[i] = S(0);
  nn::CategoricalGrad(scratch, n, action, w * d_logp, -w * S(c.ent_coef), h, logits);
  S d_value;
  t.v = static_cast<double>(detail::ValueTerm(*value, ret, old_value, c, &d_value));
  *value = w * S(c.vf_coef) * d_value;
  return t;
}

// Diagonal Gaussian policy with state-independent log_std (k dims). On entry mean[0..k) and
// *value are the outputs; on return they hold w · ∂L_j/∂mean and w · ∂L_j/∂V, and
// w · ∂L_j/∂log_std is added into d_log_std.
template <class S>
SampleTerms GaussianSampleLoss(S* mean, const S* log_std, S* d_log_std, int k, const S* action, S old_logp, S adv,
                               S* value, S ret, S old_value, const PpoLossCoefs& c, S w) {
  SampleTerms t;
  const S logp = nn::GaussianLogProb(action, mean, log_std, k);
  t.entropy = static_cast<double>(nn::GaussianEntropy(log_std, k));
  S d_logp;
  detail::Surrogate(logp, old_logp, adv, c.clip_coef, &d_logp, &t);
  // ∂/∂mean and ∂/∂log_std of w · d_logp · log π; ∂(−c_ent H)/∂log_std_i = −c_ent.
  S d_mean[kMaxActionDim];
  for (int i = 0; i < k; ++i) d_mean[i] = S(0);
  nn::GaussianLogProbGrad(action, mean, log_std, k, w * d_logp, d_mean, d_log_std);
  for (int i = 0; i < k; ++i) {
    mean[i] = d_mean[i];
    d_log_std[i] -= w * S(c.ent_coef);
  }
  S d_value;
  t.v = static_cast<double>(detail::ValueTerm(*value, ret, old_value, c, &d_value));
  *value = w * S(c.vf_coef) * d_value;
  return t;
}

}  // namespace gtos::rl
