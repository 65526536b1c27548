#include "common/game/cfr.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/core/error.h"

namespace gtos::game {

CfrSolver::CfrSolver(const TabularGame& game, CfrOptions options)
    : game_(game),
      options_(options),
      policy_(UniformPolicy(game)),
      regret_(game.num_infoset_actions(), 0.0),
      avg_sum_(game.num_infoset_actions(), 0.0),
      cf_reach_sum_(game.num_infosets(), 0.0),
      chance_(game.num_nodes(), 0.0),
      value_(game.num_nodes(), 0.0) {
  GTOS_CHECK(game.num_nodes() > 0, "CFR on an empty game");
  if (options_.regret_matching_plus) raw_regret_.assign(game.num_infoset_actions(), 0.0);
  for (auto& r : reach_) r.assign(game.num_nodes(), 0.0);
  for (int i = 0; i < game.num_infosets(); ++i) player_infosets_[game.infoset_player(i)].push_back(i);
}

void CfrSolver::Forward() {
  const int n = game_.num_nodes();
  const auto kinds = game_.kinds();
  const auto infosets = game_.infosets();
  const auto begins = game_.child_begins();
  const auto children = game_.edge_children();
  const auto probs = game_.edge_probs();
  const auto players = game_.infoset_players();
  const auto offsets = game_.infoset_offsets();
  double* r0 = reach_[0].data();
  double* r1 = reach_[1].data();
  double* rc = chance_.data();
  r0[0] = r1[0] = rc[0] = 1.0;
  for (int i = 0; i < n; ++i) {
    const int b = begins[i];
    const int e = begins[i + 1];
    if (kinds[i] == NodeKind::kChance) {
      for (int k = b; k < e; ++k) {
        const int c = children[k];
        r0[c] = r0[i];
        r1[c] = r1[i];
        rc[c] = rc[i] * probs[k];
      }
    } else if (kinds[i] == NodeKind::kDecision) {
      const int inf = infosets[i];
      const double* pol = policy_.data() + offsets[inf];
      const bool p0 = players[inf] == 0;
      for (int k = b; k < e; ++k) {
        const int c = children[k];
        const double s = pol[k - b];
        r0[c] = p0 ? r0[i] * s : r0[i];
        r1[c] = p0 ? r1[i] : r1[i] * s;
        rc[c] = rc[i];
      }
    }
  }
}

void CfrSolver::Backward(int update_player) {
  const int n = game_.num_nodes();
  const auto kinds = game_.kinds();
  const auto infosets = game_.infosets();
  const auto begins = game_.child_begins();
  const auto children = game_.edge_children();
  const auto probs = game_.edge_probs();
  const auto utils = game_.utilities0();
  const auto offsets = game_.infoset_offsets();
  double* v = value_.data();
  // Values v_0 of every node under the current policy, children first.
  for (int i = n - 1; i >= 0; --i) {
    const int b = begins[i];
    const int e = begins[i + 1];
    switch (kinds[i]) {
      case NodeKind::kTerminal: v[i] = utils[i]; break;
      case NodeKind::kChance: {
        double s = 0.0;
        for (int k = b; k < e; ++k) s += probs[k] * v[children[k]];
        v[i] = s;
        break;
      }
      case NodeKind::kDecision: {
        const double* pol = policy_.data() + offsets[infosets[i]];
        double s = 0.0;
        for (int k = b; k < e; ++k) s += pol[k - b] * v[children[k]];
        v[i] = s;
        break;
      }
    }
  }
  // Regret and average-policy increments, infoset by infoset, its histories in preorder: the
  // order in which a recursive traversal (OpenSpiel's) adds them, so that sums round alike.
  const double weight = options_.linear_averaging ? static_cast<double>(iteration_) : 1.0;
  const bool plus = options_.regret_matching_plus;
  for (int p = 0; p < 2; ++p) {
    if (update_player >= 0 && p != update_player) continue;
    const double* own_reach = reach_[p].data();
    const double* other_reach = reach_[1 - p].data();
    for (const int inf : player_infosets_[p]) {
      const int off = offsets[inf];
      const double* pol = policy_.data() + off;
      double* reg = regret_.data() + off;
      double* raw = plus ? raw_regret_.data() + off : nullptr;
      double* avg = avg_sum_.data() + off;
      double reach_sum = cf_reach_sum_[inf];
      for (const int h : game_.infoset_nodes(inf)) {
        const int b = begins[h];
        const int na = begins[h + 1] - b;
        // Counterfactual reach: the other player's reach times chance.
        const double cfr = other_reach[h] * chance_[h];
        const double own = own_reach[h];
        // v_1 = -v_0 exactly, so -(v0(c)) - (-(v0(h))) is v1(c) - v1(h) bit for bit.
        const double vh = p == 0 ? v[h] : -v[h];
        for (int a = 0; a < na; ++a) {
          const double vc = p == 0 ? v[children[b + a]] : -v[children[b + a]];
          const double r = cfr * (vc - vh);
          reg[a] += r;
          if (plus) raw[a] += r;
        }
        for (int a = 0; a < na; ++a) avg[a] += weight * own * pol[a];
        reach_sum += cfr;
      }
      cf_reach_sum_[inf] = reach_sum;
    }
  }
}

void CfrSolver::Match(int player) {
  for (int p = 0; p < 2; ++p) {
    if (player >= 0 && p != player) continue;
    for (const int inf : player_infosets_[p]) {
      const int off = game_.infoset_offset(inf);
      const int na = game_.infoset_num_actions(inf);
      double* reg = regret_.data() + off;
      double* pol = policy_.data() + off;
      if (options_.regret_matching_plus) {
        for (int a = 0; a < na; ++a) reg[a] = std::max(reg[a], 0.0);
      }
      double sum = 0.0;
      for (int a = 0; a < na; ++a) sum += std::max(reg[a], 0.0);
      if (sum > 0.0) {
        for (int a = 0; a < na; ++a) pol[a] = std::max(reg[a], 0.0) / sum;
      } else {
        for (int a = 0; a < na; ++a) pol[a] = 1.0 / na;
      }
    }
  }
}

void CfrSolver::Iterate(int iterations) {
  GTOS_CHECK(iterations >= 0, "negative iteration count");
  for (int it = 0; it < iterations; ++it) {
    ++iteration_;
    if (options_.alternating_updates) {
      for (int p = 0; p < 2; ++p) {
        Forward();
        Backward(p);
        Match(p);
      }
    } else {
      Forward();
      Backward(-1);
      Match(-1);
    }
  }
}

void CfrSolver::AveragePolicy(std::span<double> out) const {
  GTOS_CHECK(static_cast<int>(out.size()) == game_.num_infoset_actions(), "AveragePolicy: wrong output size");
  for (int inf = 0; inf < game_.num_infosets(); ++inf) {
    const int off = game_.infoset_offset(inf);
    const int na = game_.infoset_num_actions(inf);
    double sum = 0.0;
    for (int a = 0; a < na; ++a) sum += avg_sum_[off + a];
    for (int a = 0; a < na; ++a) out[off + a] = sum > 0.0 ? avg_sum_[off + a] / sum : 1.0 / na;
  }
}

std::vector<double> CfrSolver::AveragePolicy() const {
  std::vector<double> p(game_.num_infoset_actions());
  AveragePolicy(p);
  return p;
}

void SolveOptions::Validate() const {
  if (max_iterations < 1) throw Error("cfr.max_iterations must be >= 1 (got " + std::to_string(max_iterations) + ")");
  if (!(target_nash_conv >= 0.0) || !std::isfinite(target_nash_conv)) {
    throw Error("cfr.target_nash_conv must be a finite number >= 0 (got " + std::to_string(target_nash_conv) + ")");
  }
  if (check_every < 1) throw Error("cfr.check_every must be >= 1 (got " + std::to_string(check_every) + ")");
}

SolveResult SolveToConvergence(CfrSolver* solver, const SolveOptions& options) {
  options.Validate();
  SolveResult r;
  std::vector<double> avg(solver->game().num_infoset_actions());
  BestResponseSolver br(solver->game());
  while (true) {
    const int left = options.max_iterations - solver->iteration();
    solver->Iterate(std::min(options.check_every, std::max(left, 0)));
    solver->AveragePolicy(avg);
    r.nash.br_value[0] = br.Solve(avg, 0);
    r.nash.br_value[1] = br.Solve(avg, 1);
    r.nash.ev0 = ExpectedValue(solver->game(), avg);
    r.nash.nash_conv = r.nash.br_value[0] + r.nash.br_value[1];
    r.nash.exploitability = r.nash.nash_conv / 2.0;
    r.iterations = solver->iteration();
    r.converged = r.nash.nash_conv <= options.target_nash_conv;
    if (r.converged || solver->iteration() >= options.max_iterations) return r;
  }
}

}  // namespace gtos::game
