#include "common/game/features.h"

#include <algorithm>
#include <array>

#include "common/core/error.h"

namespace gtos::game {

const char* FeatureKindName(FeatureKind k) { return k == FeatureKind::kPaper ? "paper" : "race_gap"; }

FeatureKind ParseFeatureKind(const std::string& name, const std::string& where) {
  if (name == "paper") return FeatureKind::kPaper;
  if (name == "race_gap") return FeatureKind::kRaceGap;
  throw Error(where + ": features '" + name + "': expected paper or race_gap");
}

std::vector<std::string> FeatureLayout::Names() const {
  std::vector<std::string> n;
  n.reserve(size());
  for (const char* who : {"self_v", "opp_v"}) {
    for (int s = 0; s < slots(); ++s) {
      for (int d = 0; d < num_objectives; ++d) n.push_back(std::string(who) + "[" + std::to_string(s) + "][" + std::to_string(d) + "]");
    }
  }
  const std::size_t values = n.size();
  for (std::size_t i = 0; i < values; ++i) n.push_back("mask_" + n[i]);
  for (int a = 0; a < 2 * num_objectives; ++a) n.push_back("action[" + std::to_string(a) + "]");
  if (kind == FeatureKind::kPaper) {
    for (int a = 0; a < 2 * num_objectives; ++a) n.push_back("opp_action[" + std::to_string(a) + "]");
  } else {
    for (int s = 0; s < slots(); ++s) n.push_back("gap[" + std::to_string(s) + "]");
  }
  return n;
}

void WriteFeatureRow(const FeatureLayout& layout, int level, const FeatureHistory& h, int action,
                     std::span<float> out) {
  GTOS_CHECK(static_cast<int>(out.size()) == layout.size(), "feature buffer has the wrong size");
  GTOS_CHECK(level >= 0 && level < layout.slots(), "feature level out of range");
  GTOS_CHECK(static_cast<int>(h.self_v.size()) > level && static_cast<int>(h.opp_v.size()) > level,
             "feature histories shorter than the level");
  GTOS_CHECK(layout.kind != FeatureKind::kRaceGap || static_cast<int>(h.gap.size()) > level,
             "gap history shorter than the level");
  const int na = 2 * layout.num_objectives;
  GTOS_CHECK(action >= 0 && action < na, "action out of range");
  GTOS_CHECK(h.opp_prev_action >= -1 && h.opp_prev_action < na, "opponent action out of range");
  const int k = layout.num_objectives;
  std::fill(out.begin(), out.end(), 0.0f);
  for (int s = 0; s <= level; ++s) {
    for (int d = 0; d < k; ++d) {
      const int i = s * k + d;
      out[layout.self_values() + i] = static_cast<float>(h.self_v[s].v[d]);
      out[layout.opp_values() + i] = static_cast<float>(h.opp_v[s].v[d]);
      out[layout.masks() + i] = 1.0f;
      out[layout.masks() + layout.values_per_player() + i] = 1.0f;
    }
    if (layout.kind == FeatureKind::kRaceGap) out[layout.gap_history() + s] = static_cast<float>(h.gap[s]);
  }
  out[layout.action_one_hot() + action] = 1.0f;
  if (layout.kind == FeatureKind::kPaper && h.opp_prev_action >= 0) {
    out[layout.opp_action_one_hot() + h.opp_prev_action] = 1.0f;
  }
}

void WriteFeatures(const ObjectiveGame& game, const FeatureLayout& layout, int infoset, int action,
                   std::span<float> out) {
  GTOS_CHECK(layout.num_segments == game.config.num_segments && layout.num_objectives == game.config.num_objectives,
             "feature layout of another game shape");
  GTOS_CHECK(infoset >= 0 && infoset < game.game.num_infosets(), "infoset out of range");
  const int level = game.infoset_level[infoset];
  const std::int64_t code = game.infoset_code[infoset];
  const int player = game.game.infoset_player(infoset);
  std::array<ObjectivePoint, 8> ego{}, opp{};
  std::array<double, 8> gap{};
  std::array<int, 8> joint{};
  GTOS_CHECK(level < 8, "level too deep for the feature writer");
  VHistory(game.config, game.v_ego0, game.v_opp0, level, code, ego, opp);
  GTOS_CHECK(static_cast<std::int64_t>(game.segment_gap.size()) == game.config.num_segment_nodes(),
             "objective game without its segment gaps (BuildObjectiveGame sets them)");
  const std::int64_t nj = game.config.num_joint_actions();
  std::int64_t node_code = code;  // the segment node at level s on the path: code / J^(level − s)
  for (int s = level; s >= 0; --s) {
    const double g = game.segment_gap[static_cast<std::size_t>(game.config.LevelOffset(s) + node_code)];
    gap[static_cast<std::size_t>(s)] = player == 0 ? g : -g;
    node_code /= nj;
  }
  FeatureHistory h;
  const auto n = static_cast<std::size_t>(level + 1);
  h.self_v = std::span<const ObjectivePoint>(player == 0 ? ego : opp).first(n);
  h.opp_v = std::span<const ObjectivePoint>(player == 0 ? opp : ego).first(n);
  h.gap = std::span<const double>(gap).first(n);
  if (level > 0) {  // the joint action of the last decision: ego action * na + opponent action
    DecodeJointActions(game.config, level, code, joint);
    const int na = game.config.num_actions();
    const int last = joint[static_cast<std::size_t>(level - 1)];
    h.opp_prev_action = player == 0 ? last % na : last / na;
  }
  WriteFeatureRow(layout, level, h, action, out);
}

}  // namespace gtos::game
