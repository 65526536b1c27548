// The regret model's training configuration (docs/layout.md#the-rules): the `train:` section of a
// run config
// (run_config.h owns the list of sections and hands this one here), a typed struct with the
// paper's values as defaults (App. C), strict keys (an unknown key, a wrong type or an
// out-of-range value is a one-line gtos::Error naming the file and the key), written back into
// the output run directory in canonical form; its SHA-256 goes into the model header.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/nn/mlp.h"
#include "common/nn/train.h"

namespace gtos::config {

struct TrainConfig {
  std::uint64_t seed = 1;           // init, shuffling and the tree split derive from it
  std::vector<int> hidden{2048};    // hidden widths (inputs from the dataset, output 1); [] = linear
  std::string activation = "leaky_relu";  // leaky_relu (slope 0.01) | relu | tanh | linear
  std::string loss = "l1";          // l1 | l2 (mean reduction)
  double lr = 0.005;                // Adam learning rate
  int batch_size = 1024;
  int epochs = 2000;
  double adam_beta1 = 0.9;
  double adam_beta2 = 0.999;
  double adam_eps = 1e-8;
  double plateau_factor = 0.1;      // ReduceLROnPlateau on the validation loss (mode min, rel)
  int plateau_patience = 10;
  double plateau_threshold = 1e-4;
  int plateau_cooldown = 0;
  double plateau_min_lr = 0.0;
  int early_stop_patience = 0;      // epochs without a new best validation loss; 0: off
  bool restore_best = true;         // keep the parameters of the best validation epoch
  double val_fraction = 0.2;        // of the trees (not rows) held out for validation
  bool standardize = true;          // features → (x − mean) / std of the training split
  int slices = 2;                   // parts of each batch (results depend on it, not on --threads)
  // Additions beyond the paper (its behaviour is the default of each):
  double weight_decay = 0.0;        // Adam's L2 term λ·p added to the gradient (torch weight_decay)
  std::string target_center = "none";    // none | infoset: subtract each infoset's mean target
  std::string target_baseline = "none";  // none | action_mean: learn the residual over the
                                         // training mean per action (stored in the model)
  double select_fraction = 0.0;     // of the training trees held out for the plateau, early
                                    // stopping and the best epoch; 0: the held-out trees do that
  std::string select_by = "loss";   // loss | agreement | regret_given_up (needs select_fraction > 0)

  bool operator==(const TrainConfig&) const = default;
  // The network for a dataset with `inputs` features.
  nn::MlpSpec Spec(int inputs) const;
  // Training options; threads is not part of the config (results do not depend on it).
  nn::TrainOptions Options(int threads) const;
};

// Memory budget (issue 18): a config whose sizes are each in range but whose products need more
// memory than the host has is refused with the key to change, before anything is allocated.
// The budget is $GTOS_MEMORY_BUDGET_GIB (GiB, > 0) when set, else this host's physical memory.
double MemoryBudgetBytes();
// "12.3 GiB" for messages.
std::string BytesText(double bytes);
// Estimated peak bytes of training this config's network on `inputs` features: the parameters
// with their gradients, Adam moments, best copy and per-slice gradients, and one batch's
// activations and their gradients. (The dataset is counted by the run config's estimate.)
double EstimateModelBytes(const TrainConfig& config, int inputs);

// YAML holding only a `train:` section (or nothing: the defaults). A whole run config file is
// read with LoadTrainConfig (run_config.h).
TrainConfig ParseTrainConfig(const std::string& yaml_text, const std::string& where);
// Canonical YAML (a `train:` section, every key, doubles with 17 significant digits):
// ParseTrainConfig(ToYaml(c)) == c.
std::string ToYaml(const TrainConfig& config);
std::string ConfigHash(const TrainConfig& config);  // SHA-256 hex of ToYaml

}  // namespace gtos::config
