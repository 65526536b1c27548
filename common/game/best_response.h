// Exact best response, expected value, NashConv and exploitability on a TabularGame
// (Johanson et al.'s definitions as OpenSpiel's tabular_exploitability restates them):
//   BR_i(σ_{-i}): at each of i's infosets I pick argmax_a Σ_{h∈I} π_{-i}^σ(h) · V_i(h·a), where
//     π_{-i} includes chance and V_i values i's deeper infosets by their best responses; ties go
//     to the lowest action. Requires perfect recall.
//   NashConv(σ) = Σ_i [u_i(BR_i, σ_{-i}) − u_i(σ)] = BR_0 + BR_1 for a zero-sum game.
//   Exploitability = NashConv / 2.
// All values are exact tree sums (no sampling).
#pragma once

#include <span>
#include <vector>

#include "common/game/tabular_game.h"

namespace gtos::game {

// Expected utility to player 0 when both play `policy`.
double ExpectedValue(const TabularGame& game, std::span<const double> policy);

struct BestResponseResult {
  double value = 0.0;        // responder's expected utility playing BR against policy
  std::vector<int> actions;  // per infoset: the BR action for the responder's infosets, -1 otherwise
};

// Reusable buffers (no allocation per call after the first).
class BestResponseSolver {
 public:
  // Keeps a reference to game, which must outlive the solver.
  explicit BestResponseSolver(const TabularGame& game);
  explicit BestResponseSolver(TabularGame&&) = delete;
  // responder: 0 or 1. Only the opponent's part of `policy` is read.
  double Solve(std::span<const double> policy, int responder, std::vector<int>* actions = nullptr);

 private:
  double Value(int n);
  int Action(int infoset);

  const TabularGame& game_;
  std::span<const double> policy_;
  int responder_ = 0;
  double sign_ = 1.0;
  std::vector<double> reach_;  // opponent + chance reach
  std::vector<double> value_;
  std::vector<char> done_;
  std::vector<double> q_;      // per (infoset, action): Σ_h reach(h) V(h·a)
  std::vector<int> action_;    // per infoset
};

BestResponseResult BestResponse(const TabularGame& game, std::span<const double> policy, int responder);

struct NashConvResult {
  double nash_conv = 0.0;
  double exploitability = 0.0;  // nash_conv / 2
  double br_value[2] = {0.0, 0.0};
  double ev0 = 0.0;             // u_0(σ)
};

NashConvResult NashConv(const TabularGame& game, std::span<const double> policy);

}  // namespace gtos::game
