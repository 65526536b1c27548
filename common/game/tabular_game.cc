#include "common/game/tabular_game.h"

#include <cmath>
#include <string>

#include "common/core/error.h"

namespace gtos::game {

int TabularGame::FindInfoset(std::string_view name) const {
  for (int i = 0; i < num_infosets(); ++i) {
    if (infoset_name_[i] == name) return i;
  }
  return -1;
}

int GameBuilder::AddInfoset(int player, int num_actions, std::string name) {
  GTOS_CHECK(player == 0 || player == 1, "infoset player must be 0 or 1, got " + std::to_string(player));
  GTOS_CHECK(num_actions >= 1, "infoset needs at least one action");
  infoset_player_.push_back(player);
  infoset_actions_.push_back(num_actions);
  infoset_name_.push_back(std::move(name));
  return static_cast<int>(infoset_player_.size()) - 1;
}

int GameBuilder::Infoset(int player, int num_actions, const std::string& name) {
  const auto it = by_name_.find(name);
  if (it != by_name_.end()) {
    GTOS_CHECK(infoset_player_[it->second] == player && infoset_actions_[it->second] == num_actions,
               "infoset '" + name + "' reused with a different player or action count");
    return it->second;
  }
  const int id = AddInfoset(player, num_actions, name);
  by_name_.emplace(name, id);
  return id;
}

int GameBuilder::AddTerminal(double utility0) {
  GTOS_CHECK(std::isfinite(utility0), "terminal utility must be finite");
  nodes_.push_back(Node{NodeKind::kTerminal, -1, utility0, {}, {}});
  return static_cast<int>(nodes_.size()) - 1;
}

int GameBuilder::AddChance(std::span<const double> probs) {
  GTOS_CHECK(!probs.empty(), "chance node needs at least one outcome");
  Node n{NodeKind::kChance, -1, 0.0, std::vector<int>(probs.size(), -1), std::vector<double>(probs.begin(), probs.end())};
  nodes_.push_back(std::move(n));
  return static_cast<int>(nodes_.size()) - 1;
}

int GameBuilder::AddDecision(int infoset) {
  GTOS_CHECK(infoset >= 0 && infoset < static_cast<int>(infoset_player_.size()), "unknown infoset id");
  nodes_.push_back(Node{NodeKind::kDecision, infoset, 0.0, std::vector<int>(infoset_actions_[infoset], -1), {}});
  return static_cast<int>(nodes_.size()) - 1;
}

void GameBuilder::SetChild(int parent, int index, int child) {
  GTOS_CHECK(parent >= 0 && parent < static_cast<int>(nodes_.size()), "SetChild: unknown parent");
  GTOS_CHECK(child >= 0 && child < static_cast<int>(nodes_.size()), "SetChild: unknown child");
  auto& ch = nodes_[parent].children;
  GTOS_CHECK(index >= 0 && index < static_cast<int>(ch.size()), "SetChild: index out of range");
  GTOS_CHECK(ch[index] < 0, "SetChild: slot already set");
  ch[index] = child;
}

TabularGame GameBuilder::Build(int root) {
  const int n_builder = static_cast<int>(nodes_.size());
  GTOS_CHECK(root >= 0 && root < n_builder, "Build: unknown root");
  // Preorder renumbering with an explicit stack (children pushed in reverse).
  std::vector<int> new_id(n_builder, -1);
  std::vector<int> order;
  std::vector<int> parent_of;
  order.reserve(n_builder);
  std::vector<std::pair<int, int>> stack{{root, -1}};
  while (!stack.empty()) {
    const auto [b, par] = stack.back();
    stack.pop_back();
    GTOS_CHECK(new_id[b] < 0, "Build: node reached twice (not a tree)");
    new_id[b] = static_cast<int>(order.size());
    order.push_back(b);
    parent_of.push_back(par);
    const auto& ch = nodes_[b].children;
    for (int i = static_cast<int>(ch.size()) - 1; i >= 0; --i) {
      GTOS_CHECK(ch[i] >= 0, "Build: a child slot was never set");
      stack.emplace_back(ch[i], new_id[b]);
    }
  }
  GTOS_CHECK(static_cast<int>(order.size()) == n_builder, "Build: some nodes are not reachable from the root");

  TabularGame g;
  const int n = n_builder;
  g.kind_.resize(n);
  g.infoset_.assign(n, -1);
  g.child_begin_.assign(n + 1, 0);
  g.parent_ = parent_of;
  g.utility0_.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    const Node& src = nodes_[order[i]];
    g.kind_[i] = src.kind;
    g.infoset_[i] = src.infoset;
    g.utility0_[i] = src.utility0;
    g.child_begin_[i] = static_cast<int>(g.edge_child_.size());
    double psum = 0.0;
    for (std::size_t c = 0; c < src.children.size(); ++c) {
      g.edge_child_.push_back(new_id[src.children[c]]);
      const double p = src.kind == NodeKind::kChance ? src.probs[c] : 0.0;
      GTOS_CHECK(p >= 0.0, "Build: negative chance probability");
      psum += p;
      g.edge_prob_.push_back(p);
    }
    if (src.kind == NodeKind::kChance) GTOS_CHECK(std::abs(psum - 1.0) <= 1e-12, "Build: chance probabilities do not sum to 1");
  }
  g.child_begin_[n] = static_cast<int>(g.edge_child_.size());

  const int ni = static_cast<int>(infoset_player_.size());
  g.infoset_player_ = infoset_player_;
  g.infoset_name_ = std::move(infoset_name_);
  g.infoset_offset_.assign(ni + 1, 0);
  for (int i = 0; i < ni; ++i) {
    g.infoset_offset_[i + 1] = g.infoset_offset_[i] + infoset_actions_[i];
    g.max_actions_ = std::max(g.max_actions_, infoset_actions_[i]);
  }
  std::vector<int> count(ni, 0);
  for (int i = 0; i < n; ++i) {
    if (g.infoset_[i] >= 0) ++count[g.infoset_[i]];
  }
  g.infoset_member_begin_.assign(ni + 1, 0);
  for (int i = 0; i < ni; ++i) {
    GTOS_CHECK(count[i] > 0, "Build: infoset '" + g.infoset_name_[i] + "' has no node");
    g.infoset_member_begin_[i + 1] = g.infoset_member_begin_[i] + count[i];
  }
  g.infoset_members_.assign(g.infoset_member_begin_[ni], -1);
  std::vector<int> fill(g.infoset_member_begin_.begin(), g.infoset_member_begin_.end() - 1);
  for (int i = 0; i < n; ++i) {
    if (g.infoset_[i] >= 0) g.infoset_members_[fill[g.infoset_[i]]++] = i;
  }
  nodes_.clear();
  return g;
}

std::vector<double> UniformPolicy(const TabularGame& game) {
  std::vector<double> p(game.num_infoset_actions());
  for (int i = 0; i < game.num_infosets(); ++i) {
    const int na = game.infoset_num_actions(i);
    for (int a = 0; a < na; ++a) p[game.infoset_offset(i) + a] = 1.0 / na;
  }
  return p;
}

void CheckPolicy(const TabularGame& game, std::span<const double> policy) {
  GTOS_CHECK(static_cast<int>(policy.size()) == game.num_infoset_actions(), "policy has the wrong size");
  for (int i = 0; i < game.num_infosets(); ++i) {
    double s = 0.0;
    for (int a = 0; a < game.infoset_num_actions(i); ++a) {
      const double p = policy[game.infoset_offset(i) + a];
      GTOS_CHECK(p >= 0.0 && p <= 1.0 + 1e-12, "policy probability out of [0, 1]");
      s += p;
    }
    GTOS_CHECK(std::abs(s - 1.0) <= 1e-9, "policy row of infoset " + std::to_string(i) + " does not sum to 1");
  }
}

}  // namespace gtos::game
