// What matters for acting (issue 7): the online agent plays the argmax of predicted regret at
// an infoset, so the metrics group rows by infoset (tree, player, infoset id) and compare the
// predicted argmax with the true converged regret (the dataset's target, in m):
//   agreement       fraction of infosets whose predicted argmax is a true argmax (an action of
//                   maximal true target; exact ties, frequent where actions lead to the same
//                   outcome, count as agreement)
//   given_up_mean   mean over infosets of max_a t(a) − t(chosen)   (m; 0 where it agrees)
//   given_up_when_differs  the same mean over the infosets where it disagrees only
// Baselines: a constant predictor (the training split's mean target per action index: it
// plays the same action everywhere) and a uniformly random choice (expected values:
// agreement = mean |argmax set| / |A|, given up = mean over a of (max t − t(a))).
#pragma once

#include <span>
#include <vector>

#include "common/regret/regret_data.h"

namespace gtos::regret {

struct InfosetRows {
  int tree = 0, player = 0, infoset = 0;
  std::vector<int> rows;  // dataset rows, by action
};

// The infosets of the given rows, in order of first appearance.
std::vector<InfosetRows> GroupByInfoset(const RegretData& data, std::span<const int> rows);

struct ArgmaxStats {
  int infosets = 0;
  int differs = 0;
  double agreement = 0.0;
  double given_up_mean = 0.0;
  double given_up_when_differs = 0.0;  // 0 when none differs
};

// score: one value per dataset row (only the grouped rows are read); first maximum on ties.
ArgmaxStats EvaluateArgmax(const RegretData& data, std::span<const InfosetRows> groups, std::span<const double> score);
// The expected statistics of a uniformly random choice among an infoset's actions.
ArgmaxStats UniformRandomArgmax(const RegretData& data, std::span<const InfosetRows> groups);

// Per action index: the mean target over `rows` (0 for an action that never appears).
std::vector<double> MeanTargetPerAction(const RegretData& data, std::span<const int> rows);

}  // namespace gtos::regret
