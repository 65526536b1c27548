// The regret model's fit (the train task's work; `gtos-trainer --dataset` runs it directly):
// read and verify a run's regret dataset, split it by tree, standardize, train the MLP, evaluate
// it against baselines and write the outputs into the output run directory:
//   model/regret_mlp.gtosnn     the model (common/nn/model_file.h)
//   model/regret_mlp.json       sidecar: model file SHA-256, network, feature names and layout
//                               hash, dataset (folder, config hash, sidecar SHA-256), split,
//                               training summary and every metric
//   model/train_config.yaml     the effective training config (canonical; its SHA-256 is the
//                               model's train config hash)
//   model/history.csv           epoch, train_loss, val_loss, lr, seconds
//   figures/training_curve.png  train and validation loss per epoch (log10), learning rate
// Everything is read and checked before anything is written; each file is written atomically
// and the sidecar last, so a model directory is complete exactly when regret_mlp.json exists.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>

#include <nlohmann/json.hpp>

namespace gtos::regret {

inline constexpr const char* kModelFile = "regret_mlp.gtosnn";
inline constexpr const char* kModelSidecar = "regret_mlp.json";

struct FitOptions {
  std::filesystem::path dataset;      // a run directory (dataset/ inside) or the dataset folder
  std::filesystem::path out;          // output run directory (created)
  std::filesystem::path config;       // optional YAML with a train: section (empty: defaults)
  std::optional<int> epochs;          // overrides train.epochs
  std::optional<std::uint64_t> seed;  // overrides train.seed
  int threads = 2;
  bool progress = true;               // one line per epoch on stderr
};

// Returns the metrics (the sidecar's content). Throws gtos::Error on bad input.
nlohmann::json FitRegretModel(const FitOptions& options);

}  // namespace gtos::regret
