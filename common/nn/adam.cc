#include "common/nn/adam.h"

#include <cmath>

#include "common/core/error.h"

namespace gtos::nn {

Adam::Adam(Eigen::Index num_params, AdamOptions options)
    : options_(options), m_(Eigen::VectorXf::Zero(num_params)), v_(Eigen::VectorXf::Zero(num_params)) {
  GTOS_CHECK(options.beta1 >= 0 && options.beta1 < 1 && options.beta2 >= 0 && options.beta2 < 1 && options.eps >= 0 &&
                 options.weight_decay >= 0,
             "Adam: betas must be in [0, 1), eps and weight_decay >= 0");
}

void Adam::Step(std::span<float> params, std::span<const float> grads, double lr) {
  const Eigen::Index n = m_.size();
  GTOS_CHECK(static_cast<Eigen::Index>(params.size()) == n && static_cast<Eigen::Index>(grads.size()) == n,
             "Adam: parameter and gradient sizes differ from the optimizer's");
  ++step_;
  const double t = static_cast<double>(step_);
  const double bias_correction1 = 1.0 - std::pow(options_.beta1, t);
  const double bias_correction2 = 1.0 - std::pow(options_.beta2, t);
  const float step_size = static_cast<float>(lr / bias_correction1);
  const float bc2_sqrt = static_cast<float>(std::sqrt(bias_correction2));
  const float w1 = static_cast<float>(1.0 - options_.beta1);
  const float b2 = static_cast<float>(options_.beta2);
  const float c2 = static_cast<float>(1.0 - options_.beta2);
  const float eps = static_cast<float>(options_.eps);
  Eigen::Map<Eigen::ArrayXf> p(params.data(), n);
  const Eigen::Map<const Eigen::ArrayXf> g(grads.data(), n);
  auto m = m_.array();
  auto v = v_.array();
  if (options_.weight_decay != 0.0) {
    // torch: grad = grad.add(param, alpha=weight_decay), before the moments; p is the old value.
    const float wd = static_cast<float>(options_.weight_decay);
    m = m + w1 * ((g + wd * p) - m);
    v = v * b2 + (c2 * (g + wd * p)) * (g + wd * p);
  } else {
    m = m + w1 * (g - m);
    v = v * b2 + (c2 * g) * g;
  }
  p = p + (-step_size) * (m / (v.sqrt() / bc2_sqrt + eps));
}

}  // namespace gtos::nn
