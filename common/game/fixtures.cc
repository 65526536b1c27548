#include "common/game/fixtures.h"

#include <string>

#include "common/core/error.h"

namespace gtos::game {
namespace {

// Builds the betting subtree after history `h` for cards (c0, c1). Returns the builder node.
int KuhnBetting(GameBuilder* b, int c0, int c1, const std::string& h) {
  const int win0 = c0 > c1 ? 1 : -1;
  if (h == "pp") return b->AddTerminal(win0);
  if (h == "bb" || h == "pbb") return b->AddTerminal(2.0 * win0);
  if (h == "bp") return b->AddTerminal(1.0);
  if (h == "pbp") return b->AddTerminal(-1.0);
  const int mover = static_cast<int>(h.size() % 2);
  const int card = mover == 0 ? c0 : c1;
  const int inf = b->Infoset(mover, 2, std::to_string(card) + h);
  const int node = b->AddDecision(inf);
  b->SetChild(node, 0, KuhnBetting(b, c0, c1, h + "p"));
  b->SetChild(node, 1, KuhnBetting(b, c0, c1, h + "b"));
  return node;
}

}  // namespace

TabularGame KuhnPoker() {
  GameBuilder b;
  const double third[3] = {1.0 / 3, 1.0 / 3, 1.0 / 3};
  const double half[2] = {0.5, 0.5};
  const int root = b.AddChance(third);
  for (int c0 = 0; c0 < 3; ++c0) {
    const int deal1 = b.AddChance(half);
    b.SetChild(root, c0, deal1);
    int slot = 0;
    for (int c1 = 0; c1 < 3; ++c1) {
      if (c1 == c0) continue;
      b.SetChild(deal1, slot++, KuhnBetting(&b, c0, c1, ""));
    }
  }
  return b.Build(root);
}

std::vector<double> KuhnOptimalPolicy(const TabularGame& kuhn, double alpha) {
  GTOS_CHECK(alpha >= 0.0 && alpha <= 1.0 / 3 + 1e-15, "Kuhn alpha must be in [0, 1/3]");
  std::vector<double> p(kuhn.num_infoset_actions());
  auto set_bet = [&](const char* name, double bet) {
    const int i = kuhn.FindInfoset(name);
    GTOS_CHECK(i >= 0, std::string("not a Kuhn infoset: ") + name);
    p[kuhn.infoset_offset(i)] = 1.0 - bet;
    p[kuhn.infoset_offset(i) + 1] = bet;
  };
  set_bet("0", alpha);
  set_bet("0pb", 0.0);
  set_bet("1", 0.0);
  set_bet("1pb", 1.0 / 3 + alpha);
  set_bet("2", 3.0 * alpha);
  set_bet("2pb", 1.0);
  set_bet("0p", 1.0 / 3);
  set_bet("0b", 0.0);
  set_bet("1p", 0.0);
  set_bet("1b", 1.0 / 3);
  set_bet("2p", 1.0);
  set_bet("2b", 1.0);
  return p;
}

std::vector<double> FirstActionPolicy(const TabularGame& game) {
  std::vector<double> p(game.num_infoset_actions(), 0.0);
  for (int i = 0; i < game.num_infosets(); ++i) p[game.infoset_offset(i)] = 1.0;
  return p;
}

TabularGame MatrixGame(int rows, int cols, std::span<const double> payoff) {
  GTOS_CHECK(rows >= 1 && cols >= 1 && static_cast<int>(payoff.size()) == rows * cols, "matrix game shape mismatch");
  GameBuilder b;
  const int row = b.AddInfoset(0, rows, "row");
  const int col = b.AddInfoset(1, cols, "col");
  const int root = b.AddDecision(row);
  for (int r = 0; r < rows; ++r) {
    const int c_node = b.AddDecision(col);
    b.SetChild(root, r, c_node);
    for (int c = 0; c < cols; ++c) b.SetChild(c_node, c, b.AddTerminal(payoff[r * cols + c]));
  }
  return b.Build(root);
}

TabularGame BiasedMatchingPennies() {
  const double a[4] = {3, -1, -1, 1};
  return MatrixGame(2, 2, a);
}

TabularGame WeightedRps() {
  const double a[9] = {0, -1, 2, 1, 0, -1, -2, 1, 0};
  return MatrixGame(3, 3, a);
}

}  // namespace gtos::game
