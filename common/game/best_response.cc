#include "common/game/best_response.h"

#include "common/core/error.h"

namespace gtos::game {

double ExpectedValue(const TabularGame& game, std::span<const double> policy) {
  GTOS_CHECK(static_cast<int>(policy.size()) == game.num_infoset_actions(), "policy has the wrong size");
  const int n = game.num_nodes();
  std::vector<double> v(n);
  for (int i = n - 1; i >= 0; --i) {
    const int b = game.child_begin(i);
    const int nc = game.num_children(i);
    switch (game.kind(i)) {
      case NodeKind::kTerminal: v[i] = game.utility0(i); break;
      case NodeKind::kChance: {
        double s = 0.0;
        for (int a = 0; a < nc; ++a) s += game.edge_probs()[b + a] * v[game.edge_children()[b + a]];
        v[i] = s;
        break;
      }
      case NodeKind::kDecision: {
        const int off = game.infoset_offset(game.infoset(i));
        double s = 0.0;
        for (int a = 0; a < nc; ++a) s += policy[off + a] * v[game.edge_children()[b + a]];
        v[i] = s;
        break;
      }
    }
  }
  return v[0];
}

BestResponseSolver::BestResponseSolver(const TabularGame& game)
    : game_(game),
      reach_(game.num_nodes()),
      value_(game.num_nodes()),
      done_(game.num_nodes()),
      q_(game.num_infoset_actions()),
      action_(game.num_infosets()) {}

double BestResponseSolver::Solve(std::span<const double> policy, int responder, std::vector<int>* actions) {
  GTOS_CHECK(responder == 0 || responder == 1, "responder must be 0 or 1");
  GTOS_CHECK(static_cast<int>(policy.size()) == game_.num_infoset_actions(), "policy has the wrong size");
  policy_ = policy;
  responder_ = responder;
  sign_ = responder == 0 ? 1.0 : -1.0;
  // Forward pass: reach of each node under the opponent's policy and chance (preorder: parents
  // come first).
  const int n = game_.num_nodes();
  reach_[0] = 1.0;
  for (int i = 0; i < n; ++i) {
    const int b = game_.child_begin(i);
    const int nc = game_.num_children(i);
    if (game_.kind(i) == NodeKind::kChance) {
      for (int a = 0; a < nc; ++a) reach_[game_.edge_children()[b + a]] = reach_[i] * game_.edge_probs()[b + a];
    } else if (game_.kind(i) == NodeKind::kDecision) {
      const int inf = game_.infoset(i);
      const bool own = game_.infoset_player(inf) == responder;
      const int off = game_.infoset_offset(inf);
      for (int a = 0; a < nc; ++a) {
        reach_[game_.edge_children()[b + a]] = own ? reach_[i] : reach_[i] * policy[off + a];
      }
    }
  }
  std::fill(done_.begin(), done_.end(), 0);
  std::fill(q_.begin(), q_.end(), 0.0);
  std::fill(action_.begin(), action_.end(), -1);
  const double v = Value(0);
  if (actions != nullptr) {
    // Infosets never reached through Value() (below a pruned branch) still get their BR.
    for (int i = 0; i < game_.num_infosets(); ++i) {
      if (game_.infoset_player(i) == responder) Action(i);
    }
    *actions = action_;
  }
  return v;
}

double BestResponseSolver::Value(int n) {
  if (done_[n]) return value_[n];
  const int b = game_.child_begin(n);
  const int nc = game_.num_children(n);
  double v = 0.0;
  switch (game_.kind(n)) {
    case NodeKind::kTerminal: v = sign_ * game_.utility0(n); break;
    case NodeKind::kChance:
      for (int a = 0; a < nc; ++a) v += game_.edge_probs()[b + a] * Value(game_.edge_children()[b + a]);
      break;
    case NodeKind::kDecision: {
      const int inf = game_.infoset(n);
      if (game_.infoset_player(inf) == responder_) {
        v = Value(game_.edge_children()[b + Action(inf)]);
      } else {
        const int off = game_.infoset_offset(inf);
        for (int a = 0; a < nc; ++a) {
          const double p = policy_[off + a];
          if (p > 0.0) v += p * Value(game_.edge_children()[b + a]);
        }
      }
      break;
    }
  }
  done_[n] = 1;
  value_[n] = v;
  return v;
}

int BestResponseSolver::Action(int inf) {
  if (action_[inf] >= 0) return action_[inf];
  const int off = game_.infoset_offset(inf);
  const int na = game_.infoset_num_actions(inf);
  for (const int h : game_.infoset_nodes(inf)) {
    const int b = game_.child_begin(h);
    for (int a = 0; a < na; ++a) q_[off + a] += reach_[h] * Value(game_.edge_children()[b + a]);
  }
  int best = 0;
  for (int a = 1; a < na; ++a) {
    if (q_[off + a] > q_[off + best]) best = a;
  }
  action_[inf] = best;
  return best;
}

BestResponseResult BestResponse(const TabularGame& game, std::span<const double> policy, int responder) {
  BestResponseSolver s(game);
  BestResponseResult r;
  r.value = s.Solve(policy, responder, &r.actions);
  return r;
}

NashConvResult NashConv(const TabularGame& game, std::span<const double> policy) {
  BestResponseSolver s(game);
  NashConvResult r;
  r.br_value[0] = s.Solve(policy, 0);
  r.br_value[1] = s.Solve(policy, 1);
  r.ev0 = ExpectedValue(game, policy);
  r.nash_conv = r.br_value[0] + r.br_value[1];
  r.exploitability = r.nash_conv / 2.0;
  return r;
}

}  // namespace gtos::game
