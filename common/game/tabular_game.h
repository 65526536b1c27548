// A compact tabular representation of a finite two-player zero-sum extensive-form game with
// chance, for CFR and exact best response. Everything is flat arrays indexed by integers:
//  - nodes 0..num_nodes()-1 in depth-first preorder (a parent's id is below its children's;
//    node 0 is the root), each a terminal, a chance node or a decision node;
//  - the children of node n are edges [child_begin(n), child_begin(n) + num_children(n)), the
//    i-th edge being action i (decision) or outcome i (chance, with its probability);
//  - infosets 0..num_infosets()-1, each owned by one player with num_actions actions; the
//    (infoset, action) pairs of all infosets are laid out contiguously, infoset I's actions at
//    [infoset_offset(I), infoset_offset(I) + infoset_num_actions(I)) of any "flat" array
//    (policies, regrets), num_infoset_actions() entries in all.
// Utilities are stored for player 0; player 1 gets the negation (zero-sum).
//
// Simultaneous moves are represented as OpenSpiel's turn_based_simultaneous_game does: player 0
// moves, then player 1 at a node whose infoset does not reveal player 0's move of the same step
// (all of player 0's alternatives lead into one player-1 infoset). Perfect recall is assumed
// (and required by BestResponse).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace gtos::game {

enum class NodeKind : std::uint8_t { kTerminal, kChance, kDecision };

class TabularGame {
 public:
  int num_nodes() const { return static_cast<int>(kind_.size()); }
  int num_infosets() const { return static_cast<int>(infoset_player_.size()); }
  int num_infoset_actions() const { return infoset_offset_.empty() ? 0 : infoset_offset_.back(); }
  int max_actions() const { return max_actions_; }

  NodeKind kind(int n) const { return kind_[n]; }
  // Acting player of a decision node (0 or 1), -1 otherwise.
  int player(int n) const { return infoset_[n] < 0 ? -1 : infoset_player_[infoset_[n]]; }
  // Infoset of a decision node, -1 otherwise.
  int infoset(int n) const { return infoset_[n]; }
  int child_begin(int n) const { return child_begin_[n]; }
  int num_children(int n) const { return child_begin_[n + 1] - child_begin_[n]; }
  int child(int n, int i) const { return edge_child_[child_begin_[n] + i]; }
  // Probability of outcome i of a chance node.
  double chance_prob(int n, int i) const { return edge_prob_[child_begin_[n] + i]; }
  // Utility of a terminal node to player 0 (player 1 gets the negation); 0 for other nodes.
  double utility0(int n) const { return utility0_[n]; }
  int parent(int n) const { return parent_[n]; }

  int infoset_player(int i) const { return infoset_player_[i]; }
  int infoset_num_actions(int i) const { return infoset_offset_[i + 1] - infoset_offset_[i]; }
  int infoset_offset(int i) const { return infoset_offset_[i]; }
  // The decision nodes (histories) in infoset i, in preorder.
  std::span<const int> infoset_nodes(int i) const {
    return std::span<const int>(infoset_members_).subspan(infoset_member_begin_[i],
                                                          infoset_member_begin_[i + 1] - infoset_member_begin_[i]);
  }
  const std::string& infoset_name(int i) const { return infoset_name_[i]; }
  // Infoset id by name, -1 if none has that name.
  int FindInfoset(std::string_view name) const;

  // Flat arrays, for the solvers' inner loops.
  std::span<const NodeKind> kinds() const { return kind_; }
  std::span<const int> infosets() const { return infoset_; }
  std::span<const int> child_begins() const { return child_begin_; }
  std::span<const int> edge_children() const { return edge_child_; }
  std::span<const double> edge_probs() const { return edge_prob_; }
  std::span<const double> utilities0() const { return utility0_; }
  std::span<const int> infoset_players() const { return infoset_player_; }
  std::span<const int> infoset_offsets() const { return infoset_offset_; }

 private:
  friend class GameBuilder;
  std::vector<NodeKind> kind_;
  std::vector<int> infoset_;
  std::vector<int> child_begin_;  // num_nodes + 1
  std::vector<int> parent_;
  std::vector<int> edge_child_;
  std::vector<double> edge_prob_;
  std::vector<double> utility0_;
  std::vector<int> infoset_player_;
  std::vector<int> infoset_offset_;  // num_infosets + 1
  std::vector<int> infoset_member_begin_;
  std::vector<int> infoset_members_;
  std::vector<std::string> infoset_name_;
  int max_actions_ = 0;
};

// Builds a TabularGame from nodes added in any order. Node ids returned by Add* are builder ids;
// Build() renumbers into preorder from the root and checks that the nodes form a tree (every
// node reached once, every child slot set), that chance probabilities are >= 0 and sum to 1,
// and that every infoset has at least one node.
class GameBuilder {
 public:
  // A new infoset (names need not be unique). player: 0 or 1; num_actions >= 1.
  int AddInfoset(int player, int num_actions, std::string name = {});
  // The infoset with this name, created on first use; player and num_actions must agree.
  int Infoset(int player, int num_actions, const std::string& name);

  int AddTerminal(double utility0);
  int AddChance(std::span<const double> probs);
  int AddDecision(int infoset);
  void SetChild(int parent, int index, int child);

  // Consumes the builder. root: a builder node id.
  TabularGame Build(int root);

 private:
  struct Node {
    NodeKind kind;
    int infoset = -1;
    double utility0 = 0.0;
    std::vector<int> children;
    std::vector<double> probs;
  };
  std::vector<Node> nodes_;
  std::vector<int> infoset_player_;
  std::vector<int> infoset_actions_;
  std::vector<std::string> infoset_name_;
  std::unordered_map<std::string, int> by_name_;
};

// Policies are flat arrays of num_infoset_actions() probabilities.
std::vector<double> UniformPolicy(const TabularGame& game);
// Throws gtos::InternalError unless every infoset's row is a distribution (|sum - 1| <= 1e-9).
void CheckPolicy(const TabularGame& game, std::span<const double> policy);

}  // namespace gtos::game
