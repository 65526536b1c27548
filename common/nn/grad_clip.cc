#include "common/nn/grad_clip.h"

#include <cmath>

#include "common/core/error.h"

namespace gtos::nn {

double ClipGradNorm(std::span<float> grad, double max_norm) {
  GTOS_CHECK(max_norm > 0.0, "max_norm must be positive");
  double sq = 0.0;
  for (float g : grad) sq += static_cast<double>(g) * static_cast<double>(g);
  const double norm = std::sqrt(sq);
  const double coef = max_norm / (norm + 1e-6);
  if (coef < 1.0) {
    const float c = static_cast<float>(coef);
    for (float& g : grad) g *= c;
  }
  return norm;
}

}  // namespace gtos::nn
