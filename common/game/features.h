// Input features of the regret approximator g_φ(I, a) (docs/method.md#the-regret-model: "40 input
// features: V history of both players, zero-padded, with masks; one-hot action").
//
// Two layouts (FeatureKind), both 40 wide at m = 4, k = 2. A game has m segments; the V history
// of a player has m slots, slot s = the V it played in segment s (slot 0: the root V; slot s ≥ 1:
// the V after its s-th action). At the decision before segment l + 1 (level l) slots 0..l are
// known, the rest are zero-padded. The offline game's last slot (m − 1) is therefore always
// padding; it is kept so that one width serves the online race, whose decisions reach one level
// further (the paper's 40-s race: m decisions). The features are written from the point of view
// of the acting player ("self"), so one network serves both sides of the game:
//     [0,        mk)       self V history, slot-major: self_v[s][d] at s·k + d       (8)
//     [mk,       2mk)      opponent V history, same order                           (8)
//     [2mk,      4mk)      masks, element-wise for the 2mk values above, 1 = known  (16)
//     [4mk,      4mk+2k)   one-hot of the candidate action a (2k)                   (4)
//   kPaper (the paper's reading, the default; F = 4mk + 4k):
//     [4mk+2k,   4mk+4k)   one-hot of the opponent's previous action (its move at the last
//                          decision, visible to self; all zero at level 0)           (4)
//   kRaceGap (F = 4mk + 2k + m):
//     [4mk+2k,   4mk+2k+m) gap history: gap[s] = s_self − s_opp (Frenet progress, metres) at
//                          the end of segment s, the race state both players observe; known
//                          exactly where V slot s is, 0 else                          (4)
// The paper does not spell out its 40; kPaper is our reading of "V history of both players,
// zero-padded, with masks; one-hot action". kRaceGap adds what V histories do not say — which
// car leads, by how much — and was measured against it (trainer/README.md).
// V values are in the run's Objective-Space units (normalized or raw, common/objective/space.h),
// gaps in metres; the trainer standardizes them.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "common/game/objective_game.h"

namespace gtos::game {

enum class FeatureKind { kPaper, kRaceGap };
const char* FeatureKindName(FeatureKind k);  // "paper" | "race_gap"
// Throws gtos::Error "<where>: features 'x': expected paper or race_gap".
FeatureKind ParseFeatureKind(const std::string& name, const std::string& where);

struct FeatureLayout {
  int num_segments = 4;
  int num_objectives = 2;
  FeatureKind kind = FeatureKind::kPaper;

  FeatureLayout(const ObjectiveGameConfig& c, FeatureKind k)
      : num_segments(c.num_segments), num_objectives(c.num_objectives), kind(k) {}
  int slots() const { return num_segments; }
  int values_per_player() const { return num_segments * num_objectives; }
  int self_values() const { return 0; }
  int opp_values() const { return values_per_player(); }
  int masks() const { return 2 * values_per_player(); }
  int action_one_hot() const { return 4 * values_per_player(); }
  // kPaper: the opponent's previous action; kRaceGap: the gap history (-1 in the other layout).
  int opp_action_one_hot() const { return kind == FeatureKind::kPaper ? action_one_hot() + 2 * num_objectives : -1; }
  int gap_history() const { return kind == FeatureKind::kRaceGap ? action_one_hot() + 2 * num_objectives : -1; }
  int size() const {
    return action_one_hot() + 2 * num_objectives + (kind == FeatureKind::kPaper ? 2 * num_objectives : num_segments);
  }
  // Column names in order, e.g. "self_v[0][0]", "mask_opp_v[1][1]", "action[2]", "opp_action[1]",
  // "gap[0]" (the model file's layout hash is over them).
  std::vector<std::string> Names() const;
};

// Writes the features of (infoset, action) of an ObjectiveGame into out (layout.size() floats).
void WriteFeatures(const ObjectiveGame& game, const FeatureLayout& layout, int infoset, int action,
                   std::span<float> out);

// What the acting player has seen before its decision at `level`: the V histories of both
// players, the gaps at the end of each played segment (s_self − s_opp) and the opponent's
// action at the previous decision (-1: none, or unknown).
struct FeatureHistory {
  std::span<const ObjectivePoint> self_v, opp_v;  // at least level + 1 entries
  std::span<const double> gap;                    // at least level + 1 entries
  int opp_prev_action = -1;
};

// The same row from explicit histories, from the acting player's side (the online racer's path;
// WriteFeatures calls it); level < layout.slots().
void WriteFeatureRow(const FeatureLayout& layout, int level, const FeatureHistory& history, int action,
                     std::span<float> out);

}  // namespace gtos::game
