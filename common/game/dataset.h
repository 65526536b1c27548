// The regret dataset of a run: one row per (tree, infoset, action), written into the run
// directory as .npy arrays numpy reads directly, plus a JSON sidecar:
//   regret_features.npy  float32 (N, F)  features, layout in features.h (F = 40 for m=4, k=2)
//   regret_targets.npy   float32 (N, 1)  normalized converged regret (objective_game.h)
//   regret_aux.npy       float64 (N, 2)  [target in double precision, average-policy prob]
//   regret_meta.npy      int32   (N, 6)  [tree, player, level, infoset, action, segment_node]
//   regret_dataset.json  format, version, config hash, game config, feature names, target
//                        definition, counts, per-file dtype/shape/SHA-256, per-tree CFR report.
// Rows: trees in the order added, then infoset id, then action. Every file is written
// atomically (temp + fsync + rename) and the sidecar last, so a dataset is complete exactly
// when its sidecar exists and the hashes match.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/game/features.h"
#include "common/game/objective_game.h"

namespace gtos::game {

struct TreeReport {
  int tree = 0;
  int iterations = 0;
  bool converged = false;
  double nash_conv = 0.0;
  double exploitability = 0.0;
  double ev0 = 0.0;
  std::int64_t segments_simulated = 0;
  int num_infosets = 0;
};

// The game stage's effective settings as canonical JSON (keys sorted, no spaces, shortest
// round-trip doubles) and its SHA-256, for the sidecar's config_hash and for telling datasets
// of different settings apart.
nlohmann::json GameStageConfigJson(const ObjectiveGameConfig& game, const SolveOptions& solve);
std::string GameStageConfigHash(const ObjectiveGameConfig& game, const SolveOptions& solve);

class RegretDataset {
 public:
  static constexpr int kMetaColumns = 6;
  RegretDataset(const ObjectiveGameConfig& config, FeatureKind features);

  void AddTree(int tree_id, const ObjectiveGame& game, const TreeSolution& solution, std::int64_t segments_simulated);

  std::int64_t rows() const { return static_cast<std::int64_t>(targets_.size()); }
  const FeatureLayout& layout() const { return layout_; }
  const std::vector<float>& features() const { return features_; }
  const std::vector<float>& targets() const { return targets_; }
  const std::vector<double>& aux() const { return aux_; }
  const std::vector<std::int32_t>& meta() const { return meta_; }
  const std::vector<TreeReport>& trees() const { return trees_; }

  // Writes the files into dir (which must exist) and returns the sidecar's content.
  nlohmann::json Write(const std::filesystem::path& dir, const std::string& config_hash) const;

 private:
  ObjectiveGameConfig config_;
  FeatureLayout layout_;
  std::vector<float> features_;
  std::vector<float> targets_;
  std::vector<double> aux_;
  std::vector<std::int32_t> meta_;
  std::vector<TreeReport> trees_;
};

}  // namespace gtos::game
