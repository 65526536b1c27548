#include "common/nn/mlp.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <Eigen/QR>

#include "common/core/error.h"

namespace gtos::nn {
namespace {

template <class S>
using CMap = Eigen::Map<const Matrix<S>, Eigen::AlignedMax>;
template <class S>
using MMap = Eigen::Map<Matrix<S>, Eigen::AlignedMax>;
template <class S>
using CVMap = Eigen::Map<const Vector<S>, Eigen::AlignedMax>;
template <class S>
using MVMap = Eigen::Map<Vector<S>, Eigen::AlignedMax>;

template <class S>
bool Aligned(const S* p) {
  return reinterpret_cast<std::uintptr_t>(p) % EIGEN_MAX_ALIGN_BYTES == 0;
}

// In place on a layer's pre-activation z.
template <class S, class Block>
void Activate(Activation a, Block&& z) {
  switch (a) {
    case Activation::kLeakyRelu:  // = z > 0 ? z : slope·z for 0 < slope < 1
      z = z.cwiseMax(S(kLeakyReluSlope) * z);
      break;
    case Activation::kRelu:
      z = z.cwiseMax(S(0));
      break;
    case Activation::kTanh:
      z = z.array().tanh().matrix();
      break;
    case Activation::kLinear:
      break;
  }
}

// a[i] ← f'(a[i]) · g[i], with f' written in terms of the activation's output a (what PyTorch's
// backward kernels do: leaky a > 0 ? g : slope·g, relu a > 0 ? g : 0, tanh g·(1 − a²)). Plain
// loops: the compiler vectorizes them (Eigen 3.4's select is not vectorized).
template <class S>
void DerivInPlace(Activation act, S* __restrict a, const S* __restrict g, Eigen::Index n) {
  const S slope = S(kLeakyReluSlope);
  switch (act) {
    case Activation::kLeakyRelu:
      for (Eigen::Index i = 0; i < n; ++i) a[i] = a[i] > S(0) ? g[i] : g[i] * slope;
      break;
    case Activation::kRelu:
      for (Eigen::Index i = 0; i < n; ++i) a[i] = a[i] > S(0) ? g[i] : S(0);
      break;
    case Activation::kTanh:
      for (Eigen::Index i = 0; i < n; ++i) a[i] = g[i] * (S(1) - a[i] * a[i]);
      break;
    case Activation::kLinear:
      for (Eigen::Index i = 0; i < n; ++i) a[i] = g[i];
      break;
  }
}

// The same with g = w · d (the back-propagated gradient of a layer with a single output).
template <class S>
void DerivScaledInPlace(Activation act, S* __restrict a, const S* __restrict w, S d, Eigen::Index n) {
  const S slope = S(kLeakyReluSlope);
  switch (act) {
    case Activation::kLeakyRelu:
      for (Eigen::Index i = 0; i < n; ++i) {
        const S g = w[i] * d;
        a[i] = a[i] > S(0) ? g : g * slope;
      }
      break;
    case Activation::kRelu:
      for (Eigen::Index i = 0; i < n; ++i) a[i] = a[i] > S(0) ? w[i] * d : S(0);
      break;
    case Activation::kTanh:
      for (Eigen::Index i = 0; i < n; ++i) a[i] = (w[i] * d) * (S(1) - a[i] * a[i]);
      break;
    case Activation::kLinear:
      for (Eigen::Index i = 0; i < n; ++i) a[i] = w[i] * d;
      break;
  }
}

}  // namespace

const char* ActivationName(Activation a) {
  switch (a) {
    case Activation::kLeakyRelu:
      return "leaky_relu";
    case Activation::kRelu:
      return "relu";
    case Activation::kTanh:
      return "tanh";
    case Activation::kLinear:
      return "linear";
  }
  return "?";
}

const char* LossName(LossKind l) { return l == LossKind::kL1 ? "l1" : "l2"; }

Activation ParseActivation(const std::string& name, const std::string& where) {
  for (Activation a : {Activation::kLeakyRelu, Activation::kRelu, Activation::kTanh, Activation::kLinear}) {
    if (name == ActivationName(a)) return a;
  }
  throw Error(where + ": unknown activation '" + name + "' (known: leaky_relu, relu, tanh, linear)");
}

LossKind ParseLoss(const std::string& name, const std::string& where) {
  if (name == "l1") return LossKind::kL1;
  if (name == "l2") return LossKind::kL2;
  throw Error(where + ": unknown loss '" + name + "' (known: l1, l2)");
}

int MlpSpec::max_width() const { return *std::max_element(sizes.begin() + 1, sizes.end()); }

void MlpSpec::Validate() const {
  if (sizes.size() < 2) throw Error("network: give at least the input and the output size");
  for (int s : sizes) {
    if (s < 1 || s > (1 << 20)) throw Error("network: layer size " + std::to_string(s) + " is outside [1, 1048576]");
  }
}

ParamLayout::ParamLayout(const MlpSpec& spec) {
  spec.Validate();
  auto pad = [](Eigen::Index n) { return (n + kAlign - 1) / kAlign * kAlign; };
  for (int l = 0; l < spec.num_layers(); ++l) {
    const Eigen::Index in = spec.sizes[static_cast<std::size_t>(l)], out = spec.sizes[static_cast<std::size_t>(l) + 1];
    w_.push_back(size_);
    size_ += pad(out * in);
    b_.push_back(size_);
    size_ += pad(out);
    values_ += out * in + out;
  }
}

template <class S>
void InitPytorchDefault(const MlpSpec& spec, const ParamLayout& layout, Rng* rng, std::span<S> params) {
  GTOS_CHECK(static_cast<Eigen::Index>(params.size()) == layout.size(), "parameter vector has the wrong size");
  std::fill(params.begin(), params.end(), S(0));
  for (int l = 0; l < spec.num_layers(); ++l) {
    const Eigen::Index in = spec.sizes[static_cast<std::size_t>(l)], out = spec.sizes[static_cast<std::size_t>(l) + 1];
    const double bound = 1.0 / std::sqrt(static_cast<double>(in));
    for (Eigen::Index k = 0; k < out * in; ++k) params[static_cast<std::size_t>(layout.weights(l) + k)] = S(rng->Uniform(-bound, bound));
    for (Eigen::Index k = 0; k < out; ++k) params[static_cast<std::size_t>(layout.bias(l) + k)] = S(rng->Uniform(-bound, bound));
  }
}

template <class S>
void InitOrthogonal(const MlpSpec& spec, const ParamLayout& layout, std::span<const double> gains, Rng* rng,
                    std::span<S> params) {
  GTOS_CHECK(static_cast<Eigen::Index>(params.size()) == layout.size(), "parameter vector has the wrong size");
  GTOS_CHECK(static_cast<int>(gains.size()) == spec.num_layers(), "one gain per layer");
  std::fill(params.begin(), params.end(), S(0));
  for (int l = 0; l < spec.num_layers(); ++l) {
    const Eigen::Index in = spec.sizes[static_cast<std::size_t>(l)], out = spec.sizes[static_cast<std::size_t>(l) + 1];
    const Eigen::Index rows = std::max(out, in), cols = std::min(out, in);
    Eigen::MatrixXd g(rows, cols);
    for (Eigen::Index k = 0; k < g.size(); ++k) g.data()[k] = rng->Normal();
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(g);
    Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(rows, cols);
    for (Eigen::Index c = 0; c < cols; ++c) {
      if (qr.matrixQR()(c, c) < 0.0) q.col(c) = -q.col(c);
    }
    q *= gains[static_cast<std::size_t>(l)];
    Eigen::Map<Matrix<S>> w(params.data() + layout.weights(l), out, in);  // params need not be aligned here
    if (out >= in) {
      w = q.cast<S>();
    } else {
      w = q.transpose().cast<S>();
    }
  }
}

template <class S>
Workspace<S>::Workspace(const MlpSpec& spec, int chunk_cols) : chunk(chunk_cols) {
  GTOS_CHECK(chunk_cols >= 1, "workspace chunk must be positive");
  for (int l = 0; l < spec.num_layers(); ++l) act.emplace_back(spec.sizes[static_cast<std::size_t>(l) + 1], chunk);
  back.resize(spec.max_width(), chunk);
}

template <class S>
void ForwardChunk(const MlpSpec& spec, const ParamLayout& layout, const S* params, const Matrix<S>& x,
                  Eigen::Index col0, int n, Workspace<S>* ws) {
  GTOS_CHECK(n >= 0 && n <= ws->chunk && col0 >= 0 && col0 + n <= x.cols(), "chunk out of range");
  GTOS_CHECK(x.rows() == spec.inputs(), "input rows differ from the network's inputs");
  GTOS_CHECK(Aligned(params), "parameters must be aligned");
  const int layers = spec.num_layers();
  for (int l = 0; l < layers; ++l) {
    const auto li = static_cast<std::size_t>(l);
    const CMap<S> w(params + layout.weights(l), spec.sizes[li + 1], spec.sizes[li]);
    const CVMap<S> b(params + layout.bias(l), spec.sizes[li + 1]);
    auto z = ws->act[li].leftCols(n);
    if (l == 0) {
      z.noalias() = w * x.middleCols(col0, n);
    } else {
      z.noalias() = w * ws->act[li - 1].leftCols(n);
    }
    z.colwise() += b;
    if (l + 1 < layers) Activate<S>(spec.activation, z);
  }
}

template <class S>
void Forward(const MlpSpec& spec, const ParamLayout& layout, const S* params, const Matrix<S>& x, Matrix<S>* out,
             Workspace<S>* ws) {
  out->resize(spec.outputs(), x.cols());
  for (Eigen::Index c0 = 0; c0 < x.cols(); c0 += ws->chunk) {
    const int cn = static_cast<int>(std::min<Eigen::Index>(ws->chunk, x.cols() - c0));
    ForwardChunk(spec, layout, params, x, c0, cn, ws);
    out->middleCols(c0, cn) = ws->act.back().leftCols(cn);
  }
}

template <class S>
void BackwardChunk(const MlpSpec& spec, const ParamLayout& layout, const S* params, const Matrix<S>& x,
                   Eigen::Index col0, int n, S* grad, Workspace<S>* ws) {
  const int layers = spec.num_layers();
  // Backward: gW_l += δ_l · a_{l−1}ᵀ, gb_l += Σ_j δ_l[:, j], δ_{l−1} = f'(a_{l−1}) ⊙ W_lᵀ δ_l
  // (written over a_{l−1}).
  for (int l = layers - 1; l >= 0; --l) {
    const auto li = static_cast<std::size_t>(l);
    const Eigen::Index in = spec.sizes[li], out = spec.sizes[li + 1];
    const auto delta = ws->act[li].leftCols(n);
    MMap<S> gw(grad + layout.weights(l), out, in);
    MVMap<S> gb(grad + layout.bias(l), out);
    if (l == 0) {
      gw.noalias() += delta * x.middleCols(col0, n).transpose();
    } else {
      gw.noalias() += delta * ws->act[li - 1].leftCols(n).transpose();
    }
    for (int j = 0; j < n; ++j) gb += delta.col(j);
    if (l == 0) break;
    S* a = ws->act[li - 1].data();  // (in x cn), contiguous
    if (out == 1) {
      const S* w = params + layout.weights(l);  // W_l is 1 x in: contiguous
      for (int j = 0; j < n; ++j) DerivScaledInPlace(spec.activation, a + j * in, w, delta(0, j), in);
    } else {
      MMap<S> back(ws->back.data(), in, n);
      back.noalias() = CMap<S>(params + layout.weights(l), out, in).transpose() * delta;
      DerivInPlace(spec.activation, a, back.data(), in * n);
    }
  }
}

template <class S>
double LossAndGradient(const MlpSpec& spec, const ParamLayout& layout, const S* params, const Matrix<S>& x,
                       const S* y, int n, LossKind loss, S scale, S* grad, Workspace<S>* ws) {
  GTOS_CHECK(Aligned(grad), "gradient must be aligned");
  GTOS_CHECK(n <= x.cols(), "more samples than columns");
  MVMap<S>(grad, layout.size()).setZero();
  const int outs = spec.outputs();
  double total = 0.0;
  for (int c0 = 0; c0 < n; c0 += ws->chunk) {
    const int cn = std::min(ws->chunk, n - c0);
    ForwardChunk(spec, layout, params, x, c0, cn, ws);
    // Loss, and the output layer's δ = scale · dloss/dpred written over the prediction.
    S* p = ws->act.back().data();
    const S* yc = y + static_cast<std::ptrdiff_t>(c0) * outs;
    const Eigen::Index m = static_cast<Eigen::Index>(cn) * outs;
    if (loss == LossKind::kL1) {
      for (Eigen::Index i = 0; i < m; ++i) {
        const S e = p[i] - yc[i];
        total += std::abs(static_cast<double>(e));
        p[i] = e > S(0) ? scale : (e < S(0) ? -scale : S(0));
      }
    } else {
      const S s2 = S(2) * scale;
      for (Eigen::Index i = 0; i < m; ++i) {
        const S e = p[i] - yc[i];
        total += static_cast<double>(e) * static_cast<double>(e);
        p[i] = s2 * e;
      }
    }
    BackwardChunk(spec, layout, params, x, c0, cn, grad, ws);
  }
  return total;
}

double SumLoss(LossKind loss, const float* pred, const float* y, Eigen::Index count) {
  double total = 0.0;
  for (Eigen::Index i = 0; i < count; ++i) {
    const double e = static_cast<double>(pred[i] - y[i]);
    total += loss == LossKind::kL1 ? std::abs(e) : e * e;
  }
  return total;
}

#define GTOS_NN_INSTANTIATE(S)                                                                                   \
  template void InitPytorchDefault<S>(const MlpSpec&, const ParamLayout&, Rng*, std::span<S>);                 \
  template struct Workspace<S>;                                                                                \
  template void ForwardChunk<S>(const MlpSpec&, const ParamLayout&, const S*, const Matrix<S>&, Eigen::Index,  \
                                int, Workspace<S>*);                                                           \
  template void Forward<S>(const MlpSpec&, const ParamLayout&, const S*, const Matrix<S>&, Matrix<S>*,         \
                           Workspace<S>*);                                                                     \
  template void BackwardChunk<S>(const MlpSpec&, const ParamLayout&, const S*, const Matrix<S>&, Eigen::Index, int, \
                                 S*, Workspace<S>*);                                                           \
  template void InitOrthogonal<S>(const MlpSpec&, const ParamLayout&, std::span<const double>, Rng*, std::span<S>); \
  template double LossAndGradient<S>(const MlpSpec&, const ParamLayout&, const S*, const Matrix<S>&, const S*, \
                                     int, LossKind, S, S*, Workspace<S>*);
GTOS_NN_INSTANTIATE(float)
GTOS_NN_INSTANTIATE(double)
#undef GTOS_NN_INSTANTIATE

}  // namespace gtos::nn
