#include "common/game/tabular_game.h"

#include <gtest/gtest.h>

#include "common/core/error.h"
#include "common/game/fixtures.h"

namespace gtos::game {
namespace {

TEST(TabularGameTest, KuhnShape) {
  const TabularGame g = KuhnPoker();
  // OpenSpiel's Kuhn: 6 deals × 9 betting histories = 54 non-chance states, 12 infosets.
  int terminals = 0, decisions = 0, chance = 0;
  for (int n = 0; n < g.num_nodes(); ++n) {
    terminals += g.kind(n) == NodeKind::kTerminal;
    decisions += g.kind(n) == NodeKind::kDecision;
    chance += g.kind(n) == NodeKind::kChance;
  }
  EXPECT_EQ(terminals + decisions, 54);
  EXPECT_EQ(decisions, 24);
  EXPECT_EQ(chance, 4);
  EXPECT_EQ(g.num_infosets(), 12);
  EXPECT_EQ(g.num_infoset_actions(), 24);
  for (int i = 0; i < g.num_infosets(); ++i) {
    EXPECT_EQ(g.infoset_nodes(i).size(), 2u) << g.infoset_name(i);  // two possible opponent cards
    const std::string& name = g.infoset_name(i);
    EXPECT_EQ(g.infoset_player(i), static_cast<int>((name.size() - 1) % 2)) << name;
  }
  // Preorder: parents before children; root is a chance node.
  EXPECT_EQ(g.kind(0), NodeKind::kChance);
  for (int n = 1; n < g.num_nodes(); ++n) EXPECT_LT(g.parent(n), n);
  EXPECT_DOUBLE_EQ(g.chance_prob(0, 0), 1.0 / 3);
  EXPECT_GE(g.FindInfoset("1pb"), 0);
  EXPECT_EQ(g.FindInfoset("3"), -1);
}

TEST(TabularGameTest, MatrixGameHidesTheRowFromTheColumnPlayer) {
  const TabularGame g = WeightedRps();
  EXPECT_EQ(g.num_infosets(), 2);
  const int col = g.FindInfoset("col");
  ASSERT_GE(col, 0);
  EXPECT_EQ(g.infoset_nodes(col).size(), 3u);
  EXPECT_EQ(g.infoset_player(col), 1);
  // Row 0 / column 2 of A = [[0,-1,2],...] is 2.
  EXPECT_EQ(g.utility0(g.child(g.child(0, 0), 2)), 2.0);
  EXPECT_EQ(g.utility0(g.child(g.child(0, 2), 0)), -2.0);
}

TEST(TabularGameTest, BuilderRejectsBrokenTrees) {
  {
    GameBuilder b;
    const int inf = b.AddInfoset(0, 2);
    const int root = b.AddDecision(inf);
    b.SetChild(root, 0, b.AddTerminal(1.0));
    EXPECT_THROW(b.Build(root), InternalError);  // child slot 1 never set
  }
  {
    GameBuilder b;
    const double p[2] = {0.5, 0.4};
    const int root = b.AddChance(p);
    b.SetChild(root, 0, b.AddTerminal(1.0));
    b.SetChild(root, 1, b.AddTerminal(1.0));
    EXPECT_THROW(b.Build(root), InternalError);  // probabilities sum to 0.9
  }
  {
    GameBuilder b;
    const int inf = b.AddInfoset(0, 2);
    const int root = b.AddDecision(inf);
    const int t = b.AddTerminal(0.0);
    b.SetChild(root, 0, t);
    b.SetChild(root, 1, t);
    EXPECT_THROW(b.Build(root), InternalError);  // a DAG, not a tree
  }
}

}  // namespace
}  // namespace gtos::game
