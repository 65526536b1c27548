// Gradient clipping by global norm (torch.nn.utils.clip_grad_norm_ with norm_type 2): the
// gradient's Euclidean norm over all parameters (summed in double here; torch sums per-tensor
// norms in float), coef = max_norm / (norm + 1e-6), and when coef < 1 every entry is scaled by
// coef (rounded to float). Returns the norm before clipping.
#pragma once

#include <span>

namespace gtos::nn {

double ClipGradNorm(std::span<float> grad, double max_norm);

}  // namespace gtos::nn
