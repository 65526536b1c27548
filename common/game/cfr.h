// Tabular counterfactual regret minimization on a TabularGame (Zinkevich et al. 2007; CFR+:
// Tammelin 2014), with OpenSpiel CFRSolverBase's update order so that its published numbers are
// reproduced (docs/algorithms.md#cfr):
//  - iteration t = 1, 2, ...; the initial current policy is uniform;
//  - alternating updates (default): for player p = 0 then 1, one full pass with the current
//    policy that updates only p's regrets and p's average-policy sums, then (CFR+) clip p's
//    regrets at 0, then regret matching; so player 1's pass in iteration t sees player 0's
//    policy already updated in t. Simultaneous updates: one pass updates both players, then one
//    regret-matching step;
//  - regret increment at history h of infoset I: π_{-p}(h) · (v_p(h·a) − v_p(h)), π_{-p}
//    including chance; average-policy increment: w_t · π_p(h) · σ^t(I, a) with w_t = 1, or t
//    under linear averaging; regret matching σ(I,a) = R⁺(I,a) / Σ_b R⁺(I,b), uniform when the
//    sum is not positive. The average policy is S / Σ S (uniform when Σ S = 0).
// Besides the solver's regret table (clipped under CFR+) the solver keeps, for regret targets,
// the unclipped sum of instantaneous regrets Σ_t r^t(I, a) and the counterfactual reach sum
// Σ_t Σ_{h∈I} π_{-p}^{σ^t}(h) of each infoset (see RegretTarget in objective_game.h).
//
// Each iteration is four (alternating) or two (simultaneous) linear passes over the flat node
// arrays; nothing is allocated after construction.
#pragma once

#include <span>
#include <vector>

#include "common/game/best_response.h"
#include "common/game/tabular_game.h"

namespace gtos::game {

struct CfrOptions {
  bool alternating_updates = true;
  bool linear_averaging = false;
  bool regret_matching_plus = false;

  static CfrOptions Vanilla() { return CfrOptions{}; }
  static CfrOptions Plus() {
    return CfrOptions{/*alternating_updates=*/true, /*linear_averaging=*/true, /*regret_matching_plus=*/true};
  }
};

class CfrSolver {
 public:
  // Keeps a reference to game, which must outlive the solver.
  CfrSolver(const TabularGame& game, CfrOptions options);
  CfrSolver(TabularGame&&, CfrOptions) = delete;

  // Runs `iterations` more iterations.
  void Iterate(int iterations = 1);
  int iteration() const { return iteration_; }
  const TabularGame& game() const { return game_; }
  const CfrOptions& options() const { return options_; }

  // σ^{t+1}: the policy the next iteration plays.
  std::span<const double> current_policy() const { return policy_; }
  // σ̄ = S / Σ S per infoset (uniform where Σ S = 0).
  std::vector<double> AveragePolicy() const;
  void AveragePolicy(std::span<double> out) const;
  // The solver's cumulative regrets (clipped at 0 after every update under CFR+).
  std::span<const double> cumulative_regret() const { return regret_; }
  // Σ_t r^t(I, a), never clipped (equal to cumulative_regret() without CFR+).
  std::span<const double> instantaneous_regret_sum() const {
    return options_.regret_matching_plus ? std::span<const double>(raw_regret_) : std::span<const double>(regret_);
  }
  // Per infoset: Σ_t Σ_{h∈I} π_{-p}^{σ^t}(h).
  std::span<const double> counterfactual_reach_sum() const { return cf_reach_sum_; }

 private:
  void Forward();
  void Backward(int update_player);  // -1: both
  void Match(int player);            // -1: both

  const TabularGame& game_;
  CfrOptions options_;
  int iteration_ = 0;
  std::vector<double> policy_;
  std::vector<double> regret_;
  std::vector<double> raw_regret_;  // only under CFR+
  std::vector<double> avg_sum_;
  std::vector<double> cf_reach_sum_;
  std::vector<double> reach_[2];  // own reach of each player
  std::vector<double> chance_;    // chance reach
  std::vector<double> value_;     // v_0 of each node this pass
  std::vector<int> player_infosets_[2];
};

struct SolveOptions {
  CfrOptions cfr;
  int max_iterations = 10000;
  // Stop once NashConv of the average policy is at most this (same units as the utilities).
  double target_nash_conv = 1e-3;
  // NashConv is computed every check_every iterations (and at the end).
  int check_every = 100;

  void Validate() const;  // throws gtos::Error naming the field
};

struct SolveResult {
  int iterations = 0;
  bool converged = false;
  NashConvResult nash;  // of the average policy after `iterations`
};

// Runs the solver until the target NashConv or max_iterations.
SolveResult SolveToConvergence(CfrSolver* solver, const SolveOptions& options);

}  // namespace gtos::game
