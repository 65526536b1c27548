#include "common/nn/train.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "common/core/error.h"
#include "common/core/random.h"

namespace gtos::nn {
namespace {

constexpr std::uint64_t kInitStream = 1;
constexpr std::uint64_t kShuffleStream = 2;

// [begin, end) of part s of n items cut into `parts` contiguous parts.
std::pair<Eigen::Index, Eigen::Index> Part(Eigen::Index n, int parts, int s) {
  return {n * s / parts, n * (s + 1) / parts};
}

}  // namespace

void TrainOptions::Validate() const {
  auto bad = [](const std::string& what) { throw Error("training options: " + what); };
  if (!(lr > 0 && std::isfinite(lr))) bad("lr must be positive");
  if (batch_size < 1) bad("batch_size must be at least 1");
  if (epochs < 1) bad("epochs must be at least 1");
  if (slices < 1 || threads < 1 || chunk < 1) bad("slices, threads and chunk must be at least 1");
  if (early_stop_patience < 0) bad("early_stop_patience must be >= 0");
}

Trainer::Trainer(const MlpSpec& spec, const TrainOptions& options)
    : spec_(spec),
      options_(options),
      layout_(spec),
      params_(Eigen::VectorXf::Zero(layout_.size())),
      grad_(Eigen::VectorXf::Zero(layout_.size())),
      adam_(layout_.size(), options.adam) {
  options.Validate();
  const int per_slice = (options.batch_size + options.slices - 1) / options.slices;
  const int chunk = std::min(options.chunk, per_slice);
  slices_.resize(static_cast<std::size_t>(options.slices));
  for (Slice& s : slices_) {
    s.x.resize(spec.inputs(), per_slice);
    s.y.resize(spec.outputs(), per_slice);
    s.ws = Workspace<float>(spec, chunk);
    s.grad = Eigen::VectorXf::Zero(layout_.size());
  }
  workers_ = std::make_unique<SliceWorkers>(std::min(options.threads, options.slices));
}

void Trainer::InitParams() {
  Rng rng(DeriveSeed(options_.seed, kInitStream));
  InitPytorchDefault<float>(spec_, layout_, &rng, std::span<float>(params_.data(), params_.size()));
}

double Trainer::Gradient(const Samples& data, std::span<const int> idx) {
  const auto n = static_cast<Eigen::Index>(idx.size());
  GTOS_CHECK(n >= 1 && n <= options_.batch_size, "batch size out of range");
  GTOS_CHECK(data.x.rows() == spec_.inputs() && data.y.rows() == spec_.outputs(), "data shape");
  const float scale = static_cast<float>(1.0 / (static_cast<double>(n) * spec_.outputs()));
  const int parts = static_cast<int>(slices_.size());
  auto body = [&](int s) {
    Slice& sl = slices_[static_cast<std::size_t>(s)];
    const auto [b, e] = Part(n, parts, s);
    for (Eigen::Index j = b; j < e; ++j) {
      const auto col = static_cast<Eigen::Index>(idx[static_cast<std::size_t>(j)]);
      sl.x.col(j - b) = data.x.col(col);
      sl.y.col(j - b) = data.y.col(col);
    }
    sl.loss = LossAndGradient<float>(spec_, layout_, params_.data(), sl.x, sl.y.data(), static_cast<int>(e - b),
                                     options_.loss, scale, sl.grad.data(), &sl.ws);
  };
  workers_->Run(parts, body);
  // Fixed reduction order: slice 0, 1, ...
  grad_ = slices_[0].grad;
  double loss = slices_[0].loss;
  for (std::size_t s = 1; s < slices_.size(); ++s) {
    grad_ += slices_[s].grad;
    loss += slices_[s].loss;
  }
  return loss;
}

double Trainer::Step(const Samples& data, std::span<const int> idx, double lr) {
  const double loss = Gradient(data, idx);
  adam_.Step(std::span<float>(params_.data(), params_.size()), std::span<const float>(grad_.data(), grad_.size()),
             lr);
  return loss;
}

double Trainer::SumLoss(const Samples& data) {
  GTOS_CHECK(data.x.rows() == spec_.inputs() && data.y.rows() == spec_.outputs(), "data shape");
  const int parts = static_cast<int>(slices_.size());
  const int outs = spec_.outputs();
  auto body = [&](int s) {
    Slice& sl = slices_[static_cast<std::size_t>(s)];
    const auto [b, e] = Part(data.size(), parts, s);
    sl.loss = 0.0;
    for (Eigen::Index c0 = b; c0 < e; c0 += sl.ws.chunk) {
      const int cn = static_cast<int>(std::min<Eigen::Index>(sl.ws.chunk, e - c0));
      ForwardChunk<float>(spec_, layout_, params_.data(), data.x, c0, cn, &sl.ws);
      sl.loss += nn::SumLoss(options_.loss, sl.ws.act.back().data(), data.y.data() + c0 * outs,
                             static_cast<Eigen::Index>(cn) * outs);
    }
  };
  workers_->Run(parts, body);
  double loss = 0.0;
  for (const Slice& sl : slices_) loss += sl.loss;
  return loss;
}

void Trainer::Predict(const Matrix<float>& x, Matrix<float>* out) {
  GTOS_CHECK(out->rows() == spec_.outputs() && out->cols() == x.cols(), "prediction buffer shape");
  const int parts = static_cast<int>(slices_.size());
  auto body = [&](int s) {
    Slice& sl = slices_[static_cast<std::size_t>(s)];
    const auto [b, e] = Part(x.cols(), parts, s);
    for (Eigen::Index c0 = b; c0 < e; c0 += sl.ws.chunk) {
      const int cn = static_cast<int>(std::min<Eigen::Index>(sl.ws.chunk, e - c0));
      ForwardChunk<float>(spec_, layout_, params_.data(), x, c0, cn, &sl.ws);
      out->middleCols(c0, cn) = sl.ws.act.back().leftCols(cn);
    }
  };
  workers_->Run(parts, body);
}

TrainResult Train(const Samples& train, const Samples& val, Trainer* trainer, const EpochCallback& on_epoch,
                  const SelectScore& select) {
  const TrainOptions& o = trainer->options();
  GTOS_CHECK(train.size() >= 1 && val.size() >= 1, "training and validation sets must not be empty");
  const auto t0 = std::chrono::steady_clock::now();
  const double outs = trainer->spec().outputs();
  std::vector<int> perm(static_cast<std::size_t>(train.size()));
  std::iota(perm.begin(), perm.end(), 0);
  Rng shuffle(DeriveSeed(o.seed, kShuffleStream));
  ReduceLrOnPlateau plateau(o.plateau, o.lr);
  Eigen::VectorXf best_params = trainer->params();
  TrainResult r;
  r.history.reserve(static_cast<std::size_t>(o.epochs));
  r.best_val_loss = std::numeric_limits<double>::infinity();
  r.best_select = std::numeric_limits<double>::infinity();
  double lr = o.lr;
  for (int epoch = 1; epoch <= o.epochs; ++epoch) {
    // Fisher–Yates on the previous order.
    for (std::size_t i = perm.size() - 1; i > 0; --i) {
      std::swap(perm[i], perm[static_cast<std::size_t>(shuffle.UniformInt(i + 1))]);
    }
    double train_sum = 0.0;
    for (std::size_t b = 0; b < perm.size(); b += static_cast<std::size_t>(o.batch_size)) {
      const std::size_t n = std::min(perm.size() - b, static_cast<std::size_t>(o.batch_size));
      train_sum += trainer->Step(train, std::span<const int>(perm).subspan(b, n), lr);
      ++r.steps;
    }
    EpochRecord rec;
    rec.epoch = epoch;
    rec.lr = lr;
    rec.train_loss = train_sum / (static_cast<double>(train.size()) * outs);
    rec.val_loss = trainer->SumLoss(val) / (static_cast<double>(val.size()) * outs);
    rec.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rec.select = select ? select(*trainer) : rec.val_loss;
    if (rec.select < r.best_select) {
      rec.best = true;
      r.best_select = rec.select;
      r.best_val_loss = rec.val_loss;
      r.best_epoch = epoch;
      if (o.restore_best) best_params = trainer->params();
    }
    lr = plateau.Step(rec.val_loss);
    r.history.push_back(rec);
    if (on_epoch) on_epoch(rec);
    if (o.early_stop_patience > 0 && epoch - r.best_epoch >= o.early_stop_patience) {
      r.early_stopped = true;
      break;
    }
  }
  if (o.restore_best && r.best_epoch > 0) trainer->params() = best_params;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace gtos::nn
