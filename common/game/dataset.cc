#include "common/game/dataset.h"

#include <span>

#include "common/io/atomic_file.h"
#include "common/io/npy.h"
#include "common/io/sha256.h"

namespace gtos::game {

nlohmann::json GameStageConfigJson(const ObjectiveGameConfig& game, const SolveOptions& solve) {
  return nlohmann::json{
      {"game",
       {{"num_segments", game.num_segments},
        {"num_objectives", game.num_objectives},
        {"step", game.step},
        {"horizon_s", game.horizon_s}}},
      {"cfr",
       {{"alternating_updates", solve.cfr.alternating_updates},
        {"linear_averaging", solve.cfr.linear_averaging},
        {"regret_matching_plus", solve.cfr.regret_matching_plus}}},
      {"max_iterations", solve.max_iterations},
      {"target_nash_conv", solve.target_nash_conv},
      {"check_every", solve.check_every},
  };
}

std::string GameStageConfigHash(const ObjectiveGameConfig& game, const SolveOptions& solve) {
  return io::Sha256Hex(GameStageConfigJson(game, solve).dump());
}

RegretDataset::RegretDataset(const ObjectiveGameConfig& config, FeatureKind features)
    : config_(config), layout_(config, features) {
  config.Validate();
}

void RegretDataset::AddTree(int tree_id, const ObjectiveGame& g, const TreeSolution& s, std::int64_t segments) {
  GTOS_CHECK(g.config.num_segments == config_.num_segments && g.config.num_objectives == config_.num_objectives,
             "tree config differs from the dataset's");
  GTOS_CHECK(static_cast<int>(s.target.size()) == g.game.num_infoset_actions() &&
                 s.average_policy.size() == s.target.size(),
             "solution does not match the game");
  const int f = layout_.size();
  for (int inf = 0; inf < g.game.num_infosets(); ++inf) {
    for (int a = 0; a < g.game.infoset_num_actions(inf); ++a) {
      const std::size_t row = targets_.size();
      features_.resize((row + 1) * f);
      WriteFeatures(g, layout_, inf, a, std::span<float>(features_).subspan(row * f, f));
      const int k = g.game.infoset_offset(inf) + a;
      targets_.push_back(static_cast<float>(s.target[k]));
      aux_.push_back(s.target[k]);
      aux_.push_back(s.average_policy[k]);
      const std::int32_t m[kMetaColumns] = {tree_id,
                                            g.game.infoset_player(inf),
                                            g.infoset_level[inf],
                                            inf,
                                            a,
                                            static_cast<std::int32_t>(g.infoset_segment_node[inf])};
      meta_.insert(meta_.end(), m, m + kMetaColumns);
    }
  }
  trees_.push_back(TreeReport{tree_id, s.solve.iterations, s.solve.converged, s.solve.nash.nash_conv,
                              s.solve.nash.exploitability, s.solve.nash.ev0, segments, g.game.num_infosets()});
}

nlohmann::json RegretDataset::Write(const std::filesystem::path& dir, const std::string& config_hash) const {
  using nlohmann::json;
  const auto n = static_cast<std::size_t>(rows());
  const auto f = static_cast<std::size_t>(layout_.size());
  json files = json::object();
  auto entry = [&](const char* key, const char* file, io::NpyDtype dt, std::size_t r, std::size_t c,
                   const std::string& sha) {
    files[key] = json{{"file", file}, {"dtype", io::NpyDescr(dt)}, {"shape", {r, c}}, {"sha256", sha}};
  };
  entry("features", "regret_features.npy", io::NpyDtype::kFloat32, n, f,
        io::WriteNpy(dir / "regret_features.npy", std::span<const float>(features_), n, f));
  entry("targets", "regret_targets.npy", io::NpyDtype::kFloat32, n, 1,
        io::WriteNpy(dir / "regret_targets.npy", std::span<const float>(targets_), n, 1));
  entry("aux", "regret_aux.npy", io::NpyDtype::kFloat64, n, 2,
        io::WriteNpy(dir / "regret_aux.npy", std::span<const double>(aux_), n, 2));
  entry("meta", "regret_meta.npy", io::NpyDtype::kInt32, n, kMetaColumns,
        io::WriteNpy(dir / "regret_meta.npy", std::span<const std::int32_t>(meta_), n, kMetaColumns));
  json trees = json::array();
  std::int64_t segments = 0;
  for (const TreeReport& t : trees_) {
    segments += t.segments_simulated;
    trees.push_back(json{{"tree", t.tree},
                         {"iterations", t.iterations},
                         {"converged", t.converged},
                         {"nash_conv", t.nash_conv},
                         {"exploitability", t.exploitability},
                         {"ev0", t.ev0},
                         {"segments_simulated", t.segments_simulated},
                         {"infosets", t.num_infosets}});
  }
  json side{
      {"format", "gtos-regret-dataset"},
      {"version", 1},
      {"config_hash", config_hash},
      {"game",
       {{"num_segments", config_.num_segments},
        {"num_objectives", config_.num_objectives},
        {"step", config_.step},
        {"horizon_s", config_.horizon_s}}},
      {"features",
       {{"size", layout_.size()}, {"layout", FeatureKindName(layout_.kind)}, {"names", layout_.Names()},
        {"doc", "common/game/features.h"}}},
      {"target",
       "sum_t r^t(I,a) / sum_t pi_-p^t(I): unclipped instantaneous counterfactual regret summed over the CFR run, "
       "divided by the summed counterfactual reach of I (utility units, metres); see common/game/objective_game.h"},
      {"meta_columns", {"tree", "player", "level", "infoset", "action", "segment_node"}},
      {"aux_columns", {"target_f64", "average_policy"}},
      {"counts", {{"rows", n}, {"trees", trees_.size()}, {"segments_simulated", segments}}},
      {"files", files},
      {"trees", trees},
  };
  io::WriteJsonAtomic(dir / "regret_dataset.json", side);
  return side;
}

}  // namespace gtos::game
