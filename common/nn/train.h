// Minibatch training of an MlpSpec network (issue 7; paper App. C: L1 loss, Adam lr 0.005,
// ReduceLROnPlateau on the validation loss with patience 10, batch 1024, 2000 epochs).
//
// Parallelism and determinism: every batch is cut into `slices` contiguous parts (sample
// order of the shuffled batch); each slice's loss and gradient are computed into the slice's
// own buffers, chunk by chunk (`chunk` samples at a time, so that the 2048 x chunk hidden
// activations stay in cache), and the slice gradients are added in slice order before the Adam
// step. `threads` only says how many threads run the slices, so for a given seed, slices and
// chunk the result is bitwise identical for any thread count (tested for 1 and 2), on the same
// machine and build (Eigen's kernels and blocking depend on the CPU's vector width and cache sizes).
//
// Allocation: the Trainer allocates everything when it is built (parameters, Adam state,
// per-slice batch copies, activations and gradients, worker threads); Step, SumLoss and Predict
// allocate nothing (tested by counting malloc and operator new). Eigen's GEMM packing blocks go
// on the stack (EIGEN_STACK_ALLOCATION_LIMIT, see CMakeLists.txt).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "common/nn/adam.h"
#include "common/nn/mlp.h"
#include "common/nn/plateau.h"
#include "common/nn/slice_workers.h"

namespace gtos::nn {

struct TrainOptions {
  LossKind loss = LossKind::kL1;
  double lr = 0.005;
  int batch_size = 1024;
  int epochs = 2000;
  AdamOptions adam;
  PlateauOptions plateau;  // on the validation loss, once per epoch
  // Stop after this many epochs without a new lowest validation loss; 0: never.
  int early_stop_patience = 0;
  // End with the parameters of the epoch with the lowest validation loss (else the last ones).
  bool restore_best = true;
  std::uint64_t seed = 1;  // init: DeriveSeed(seed, 1); shuffling: DeriveSeed(seed, 2)
  int slices = 2;          // parts of every batch; results depend on it
  int threads = 2;         // threads running the slices (clamped to slices); results do not
  int chunk = 64;          // samples per cache block; results depend on it
  void Validate() const;   // gtos::Error on an out-of-range value
};

// A data split, already standardized: x (inputs x N), y (outputs x N), one sample per column.
struct Samples {
  Matrix<float> x;
  Matrix<float> y;
  Eigen::Index size() const { return x.cols(); }
};

class Trainer {
 public:
  Trainer(const MlpSpec& spec, const TrainOptions& options);

  const MlpSpec& spec() const { return spec_; }
  const ParamLayout& layout() const { return layout_; }
  const TrainOptions& options() const { return options_; }
  Eigen::VectorXf& params() { return params_; }
  const Eigen::VectorXf& params() const { return params_; }
  const Eigen::VectorXf& grad() const { return grad_; }  // of the last Step
  const Adam& adam() const { return adam_; }

  // PyTorch's default init from Rng(DeriveSeed(options.seed, 1)).
  void InitParams();
  // The mean-reduced loss of the samples idx (1 <= size <= batch_size) of data and one Adam
  // step with learning rate lr; returns the summed (not mean) loss before the step.
  double Step(const Samples& data, std::span<const int> idx, double lr);
  // Gradient only (no step): grad() afterwards. Returns the summed loss.
  double Gradient(const Samples& data, std::span<const int> idx);
  // Summed loss over all samples of data, forward only.
  double SumLoss(const Samples& data);
  // out (outputs x x.cols()) must be allocated by the caller.
  void Predict(const Matrix<float>& x, Matrix<float>* out);

 private:
  struct Slice {
    Matrix<float> x, y;  // gathered batch part
    Workspace<float> ws;
    Eigen::VectorXf grad;
    double loss = 0.0;
  };

  MlpSpec spec_;
  TrainOptions options_;
  ParamLayout layout_;
  Eigen::VectorXf params_, grad_;
  Adam adam_;
  std::vector<Slice> slices_;
  std::unique_ptr<SliceWorkers> workers_;
};

struct EpochRecord {
  int epoch = 0;          // 1-based
  double train_loss = 0;  // mean over the epoch's batches as they were trained
  double val_loss = 0;    // after the epoch
  double lr = 0;          // used during the epoch
  double seconds = 0;     // since training started
  double select = 0;      // the selection score (= val_loss without a selector)
  bool best = false;      // a new lowest selection score
};

struct TrainResult {
  std::vector<EpochRecord> history;
  int best_epoch = 0;
  double best_val_loss = 0;  // the validation loss of the best epoch
  double best_select = 0;    // its selection score (= best_val_loss without a selector)
  bool early_stopped = false;
  std::int64_t steps = 0;
  double seconds = 0;
};

using EpochCallback = std::function<void(const EpochRecord&)>;
// Called after every epoch with the current parameters; lower is better. It should allocate
// nothing per call (it runs once per epoch, not per batch).
using SelectScore = std::function<double(Trainer&)>;

// Trains trainer's parameters (initialize them first) for options.epochs epochs over train
// (shuffled each epoch, last batch partial), validating on val (non-empty) after every epoch.
// ReduceLROnPlateau always follows the validation loss. The best epoch (restore_best, early
// stopping, TrainResult::best_*) follows `select` if given, else the validation loss.
TrainResult Train(const Samples& train, const Samples& val, Trainer* trainer, const EpochCallback& on_epoch = {},
                  const SelectScore& select = {});

}  // namespace gtos::nn
