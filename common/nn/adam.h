// Adam (Kingma & Ba 2015) with torch.optim.Adam's semantics (amsgrad off, maximize off,
// weight_decay as torch's L2 form, not AdamW's decoupled one): per step t = 1, 2, ...
//   g ← g + λ·p                                  (only if λ = weight_decay ≠ 0; grad.add(param, alpha=λ))
//   m ← m + (1 − β1)(g − m)                      (torch: exp_avg.lerp_(grad, 1 − β1))
//   v ← β2·v + (1 − β2)·g·g                      (exp_avg_sq.mul_(β2).addcmul_(g, g, 1 − β2))
//   step_size = lr / (1 − β1^t)                  (scalars in double, as Python floats)
//   denom     = √v / √(1 − β2^t) + ε
//   p ← p − step_size · m / denom                (param.addcdiv_(exp_avg, denom, −step_size))
// Elementwise math in float with the double scalars rounded to float, in torch's order.
#pragma once

#include <cstdint>
#include <span>

#include <Eigen/Core>

namespace gtos::nn {

struct AdamOptions {
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;
  double weight_decay = 0.0;  // λ >= 0; 0 is the paper's (and torch's default)
  bool operator==(const AdamOptions&) const = default;
};

class Adam {
 public:
  Adam(Eigen::Index num_params, AdamOptions options);

  // One step with learning rate lr; params and grads have num_params entries.
  void Step(std::span<float> params, std::span<const float> grads, double lr);

  std::int64_t steps() const { return step_; }
  const Eigen::VectorXf& exp_avg() const { return m_; }
  const Eigen::VectorXf& exp_avg_sq() const { return v_; }
  const AdamOptions& options() const { return options_; }

 private:
  AdamOptions options_;
  Eigen::VectorXf m_, v_;
  std::int64_t step_ = 0;
};

}  // namespace gtos::nn
