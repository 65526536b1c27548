// Multilayer perceptron on Eigen: the regret approximator g_φ (issue 7; paper App. C:
// 40 → 2048 → 1, leaky ReLU). Dense layers y = W x + b, one activation for every hidden layer,
// a linear output layer.
//
// Data layout: a batch is a column-major matrix with one sample per column, x: (inputs x n),
// so a dataset row (row-major, one sample's features contiguous) is one column.
// Parameters live in one flat vector (ParamLayout): per layer l, W_l (sizes[l+1] x sizes[l],
// column-major), then b_l (sizes[l+1]); every block starts on a multiple of 16 scalars so that
// each block is 64-byte aligned when the vector is. The flat vector makes Adam one vectorized
// loop and the model file one payload.
//
// The math (forward, loss, backward) is templated on the scalar: float for training and
// inference, double for the gradient checks of the tests, the same code.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/core/random.h"

namespace gtos::nn {

// PyTorch nn.LeakyReLU's default negative_slope.
constexpr double kLeakyReluSlope = 0.01;

enum class Activation { kLeakyRelu, kRelu, kTanh, kLinear };
enum class LossKind { kL1, kL2 };  // nn.L1Loss / nn.MSELoss, reduction "mean"

// "leaky_relu", "relu", "tanh", "linear"; "l1", "l2".
const char* ActivationName(Activation a);
const char* LossName(LossKind l);
// Throw gtos::Error "<where>: unknown activation 'x' (known: ...)" on an unknown name.
Activation ParseActivation(const std::string& name, const std::string& where);
LossKind ParseLoss(const std::string& name, const std::string& where);

struct MlpSpec {
  std::vector<int> sizes{40, 2048, 1};  // inputs, hidden..., outputs
  Activation activation = Activation::kLeakyRelu;  // of the hidden layers; the output is linear

  int inputs() const { return sizes.front(); }
  int outputs() const { return sizes.back(); }
  int num_layers() const { return static_cast<int>(sizes.size()) - 1; }
  int max_width() const;  // widest layer output
  // Throws gtos::Error when there are fewer than 2 sizes or a size is outside [1, 1 << 20].
  void Validate() const;
  bool operator==(const MlpSpec&) const = default;
};

class ParamLayout {
 public:
  static constexpr Eigen::Index kAlign = 16;  // scalars
  explicit ParamLayout(const MlpSpec& spec);

  Eigen::Index weights(int layer) const { return w_[static_cast<std::size_t>(layer)]; }
  Eigen::Index bias(int layer) const { return b_[static_cast<std::size_t>(layer)]; }
  Eigen::Index size() const { return size_; }          // with padding
  Eigen::Index num_values() const { return values_; }  // parameters, without padding

 private:
  std::vector<Eigen::Index> w_, b_;
  Eigen::Index size_ = 0, values_ = 0;
};

// PyTorch's default nn.Linear init (kaiming_uniform_(a = √5) for W, the same bound for b):
// every W_l and b_l entry ~ U(−1/√fan_in, 1/√fan_in), fan_in = sizes[l], drawn in layer order,
// W column-major then b, from rng (as double, rounded to the scalar). Padding is set to 0.
template <class S>
void InitPytorchDefault(const MlpSpec& spec, const ParamLayout& layout, Rng* rng, std::span<S> params);

// Orthogonal init (Saxe et al. 2014; torch.nn.init.orthogonal_'s construction): per layer l, a
// (rows x cols) matrix of standard normals from rng (Rng::Normal, rows = max(out, in), column-major,
// layers in order) is QR-factored (Householder), Q's columns get the signs of R's diagonal, and
// W_l = gains[l] · Q (transposed when out < in), so W_l has orthonormal rows or columns scaled by
// the gain. Biases and padding are 0. gains: one per layer (CleanRL's PPO: √2 hidden, 0.01 for a
// policy head, 1 for a value head).
template <class S>
void InitOrthogonal(const MlpSpec& spec, const ParamLayout& layout, std::span<const double> gains, Rng* rng,
                    std::span<S> params);

template <class S>
using Matrix = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
template <class S>
using Vector = Eigen::Matrix<S, Eigen::Dynamic, 1>;

// Per-thread scratch of Forward / LossAndGradient, for chunks of up to `chunk` samples: batches
// are processed chunk by chunk so that a chunk's activations (2048 x chunk) stay in cache.
template <class S>
struct Workspace {
  Workspace() = default;
  Workspace(const MlpSpec& spec, int chunk);
  int chunk = 0;
  std::vector<Matrix<S>> act;  // act[l]: output of layer l, (sizes[l+1] x chunk)
  Matrix<S> back;              // Wᵀ·δ of a layer with several outputs, (max hidden x chunk)
};

// Forward pass of the n samples x.middleCols(col0, n) (n <= ws->chunk): the outputs are
// ws->act.back().leftCols(n). params: layout.size() scalars, 64-byte aligned.
template <class S>
void ForwardChunk(const MlpSpec& spec, const ParamLayout& layout, const S* params, const Matrix<S>& x,
                  Eigen::Index col0, int n, Workspace<S>* ws);

// Forward pass of all x.cols() samples, chunk by chunk; out: (outputs x x.cols()).
template <class S>
void Forward(const MlpSpec& spec, const ParamLayout& layout, const S* params, const Matrix<S>& x, Matrix<S>* out,
             Workspace<S>* ws);

// Backward pass of the chunk that ForwardChunk(…, x, col0, n, ws) just computed, for a caller's
// loss: on entry ws->act.back().leftCols(n) holds dL/d(output) (written over the outputs); adds
// dL/dparams into grad (layout.size() scalars, aligned; not zeroed here). The hidden activations
// in ws are overwritten. Allocates nothing.
template <class S>
void BackwardChunk(const MlpSpec& spec, const ParamLayout& layout, const S* params, const Matrix<S>& x,
                   Eigen::Index col0, int n, S* grad, Workspace<S>* ws);

// Loss and gradient of the first n samples (columns) of x against y (outputs x n, column-major:
// y[j * outputs + o]): returns Σ_j Σ_o loss(pred − y) (|e| for L1, e² for L2, summed in double)
// and writes into grad (layout.size() scalars, aligned, overwritten) the gradient of
// scale · that sum. scale = 1 / (batch size · outputs) gives PyTorch's "mean" reduction; the
// batch may be split over several calls that each get the whole batch's scale, and the
// gradients added. L1's derivative at e = 0 is 0 (torch.sign).
template <class S>
double LossAndGradient(const MlpSpec& spec, const ParamLayout& layout, const S* params, const Matrix<S>& x,
                       const S* y, int n, LossKind loss, S scale, S* grad, Workspace<S>* ws);

// The per-element loss summed in double, without a gradient (validation).
double SumLoss(LossKind loss, const float* pred, const float* y, Eigen::Index count);

}  // namespace gtos::nn
