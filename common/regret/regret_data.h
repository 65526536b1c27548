// The regret dataset of a run directory (common/game/dataset.h), read and verified for training:
// the sidecar regret_dataset.json is parsed, every .npy's SHA-256, dtype and shape are checked
// against it, the arrays against each other (same rows, features = the sidecar's names, 1 target
// column, 2 aux, 6 meta) and every value for being finite. Any failure is a one-line gtos::Error
// naming the file. Then the split by tree (meta column 0): validation measures how well the
// network generalizes to starting pairs it has not seen.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace gtos::regret {

struct RegretData {
  std::filesystem::path dir;            // the folder holding regret_dataset.json
  int rows = 0;
  int features = 0;
  std::vector<std::string> feature_names;
  std::vector<float> x;                 // (rows x features) row-major
  std::vector<float> y;                 // (rows) target, float32
  std::vector<double> y64;              // (rows) target in double (aux column 0)
  std::vector<std::int32_t> meta;       // (rows x 6): tree, player, level, infoset, action, segment_node
  std::string config_hash;              // the dataset's (game stage config)
  std::string sidecar_sha256;

  int tree(int row) const { return meta[static_cast<std::size_t>(row) * 6]; }
  int player(int row) const { return meta[static_cast<std::size_t>(row) * 6 + 1]; }
  int infoset(int row) const { return meta[static_cast<std::size_t>(row) * 6 + 3]; }
  int action(int row) const { return meta[static_cast<std::size_t>(row) * 6 + 4]; }
};

// dir: a run directory (its dataset/ is read) or the dataset folder itself.
RegretData LoadRegretData(const std::filesystem::path& dir);

struct TreeSplit {
  std::vector<int> train_trees, val_trees;  // sorted
  std::vector<int> train_rows, val_rows;    // ascending
};
// round(val_fraction · trees) trees (at least 1, at most trees − 1), drawn by a Fisher–Yates
// shuffle of the sorted tree ids with Rng(DeriveSeed(seed, 3)). Needs at least 2 trees.
TreeSplit SplitByTree(const RegretData& data, double val_fraction, std::uint64_t seed);
// The same split of the trees of `rows` only (ascending row indices), shuffled with Rng(rng_seed):
// the trainer's inner split of the training trees (select_fraction) uses DeriveSeed(seed, 4).
TreeSplit SplitRowsByTree(const RegretData& data, std::span<const int> rows, double val_fraction,
                          std::uint64_t rng_seed);

}  // namespace gtos::regret
