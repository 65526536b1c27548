// Known games for tests and benchmarks (docs/algorithms.md#test-games).
#pragma once

#include <span>
#include <vector>

#include "common/game/tabular_game.h"

namespace gtos::game {

// Kuhn poker as OpenSpiel defines it: cards 0, 1, 2, ante 1; chance deals player 0's card then
// player 1's (6 deals of 1/6); actions 0 = pass, 1 = bet; infoset names are the mover's card
// followed by the history in 'p'/'b' ("0", "1pb", "2b", ...): 12 infosets, 24 decision nodes,
// 30 terminals, 4 chance nodes.
TabularGame KuhnPoker();

// Leduc poker as OpenSpiel defines it: cards J1 J2 Q1 Q2 K1 K2 (ids 0..5, rank id / 2), ante
// 1; chance deals player 0's then player 1's private card; two betting rounds (player 0 first
// in both), the public card dealt uniformly from the 4 left between them; actions 0 = fold
// (only when facing a bet), 1 = call/check, 2 = raise (2 in round 1, 4 in round 2; at most 2
// raises per round); a round ends when both checked or a raise was called; showdown: a pair
// with the public card wins, else the higher rank, equal ranks split. 936 infosets.
TabularGame LeducPoker();

// Kuhn's optimal family for α ∈ [0, 1/3] (value −1/18 to player 0), on KuhnPoker()'s infosets.
std::vector<double> KuhnOptimalPolicy(const TabularGame& kuhn, double alpha);

// Policy that plays action 0 everywhere.
std::vector<double> FirstActionPolicy(const TabularGame& game);

// A zero-sum matrix game, sequentialized: the row player (0) moves at the root (infoset "row"),
// the column player (1) at `rows` nodes that all share infoset "col" (it does not see the row).
// payoff: rows × cols, row-major, utility to the row player.
TabularGame MatrixGame(int rows, int cols, std::span<const double> payoff);

// A = [[3, −1], [−1, 1]]: Nash (1/3, 2/3) for both, value 1/3.
TabularGame BiasedMatchingPennies();
// A = [[0, −1, 2], [1, 0, −1], [−2, 1, 0]]: Nash (1/4, 1/2, 1/4) for both, value 0.
TabularGame WeightedRps();

}  // namespace gtos::game
