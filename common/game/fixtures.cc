#include "common/game/fixtures.h"

#include <string>
#include <vector>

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
  std::string name = std::to_string(card);
  name += h;
  const int inf = b->Infoset(mover, 2, name);
  const int node = b->AddDecision(inf);
  b->SetChild(node, 0, KuhnBetting(b, c0, c1, h + "p"));
  b->SetChild(node, 1, KuhnBetting(b, c0, c1, h + "b"));
  return node;
}

struct LeducState {
  int cards[2] = {-1, -1};
  int public_card = -1;
  int round = 1;
  int stakes = 1;
  int contrib[2] = {1, 1};
  int raises = 0;
  int calls = 0;
  int player = 0;
  std::string seq[2];  // betting of round 1 and 2, 'f' / 'c' / 'r'
};

int LeducShowdown(const LeducState& s) {
  // Utility to player 0 at a showdown with equal contributions.
  auto strength = [&](int p) {
    const int r = s.cards[p] / 2, pub = s.public_card / 2;
    return r == pub ? 100 + r : r;
  };
  const int a = strength(0), b = strength(1);
  return a > b ? s.contrib[1] : (a < b ? -s.contrib[0] : 0);
}

int LeducBetting(GameBuilder* b, LeducState s);

int LeducPublicDeal(GameBuilder* b, const LeducState& s) {
  std::vector<int> left;
  for (int c = 0; c < 6; ++c) {
    if (c != s.cards[0] && c != s.cards[1]) left.push_back(c);
  }
  const std::vector<double> probs(left.size(), 1.0 / static_cast<double>(left.size()));
  const int node = b->AddChance(probs);
  for (std::size_t i = 0; i < left.size(); ++i) {
    LeducState t = s;
    t.public_card = left[i];
    t.round = 2;
    t.raises = 0;
    t.calls = 0;
    t.player = 0;
    b->SetChild(node, static_cast<int>(i), LeducBetting(b, t));
  }
  return node;
}

// After an action: the round may end (next round or showdown).
int LeducAfter(GameBuilder* b, LeducState s) {
  const bool round_over = (s.raises == 0 && s.calls == 2) || (s.raises > 0 && s.calls == 1);
  if (!round_over) return LeducBetting(b, s);
  if (s.round == 1) return LeducPublicDeal(b, s);
  return b->AddTerminal(LeducShowdown(s));
}

int LeducBetting(GameBuilder* b, LeducState s) {
  const int p = s.player;
  const bool can_fold = s.stakes > s.contrib[p];
  const bool can_raise = s.raises < 2;
  std::vector<int> actions;
  if (can_fold) actions.push_back(0);
  actions.push_back(1);
  if (can_raise) actions.push_back(2);
  std::string key = "p";
  key.append(std::to_string(p)).append(" card ").append(std::to_string(s.cards[p]));
  key.append(" pub ").append(std::to_string(s.public_card)).append(" r1 ").append(s.seq[0]);
  key.append(" r2 ").append(s.seq[1]);
  const int inf = b->Infoset(p, static_cast<int>(actions.size()), key);
  const int node = b->AddDecision(inf);
  for (std::size_t i = 0; i < actions.size(); ++i) {
    LeducState t = s;
    const int a = actions[i];
    int child = -1;
    if (a == 0) {
      // The folder loses what it has put in.
      child = b->AddTerminal(p == 0 ? -t.contrib[0] : t.contrib[1]);
    } else if (a == 1) {
      t.contrib[p] = t.stakes;
      ++t.calls;
      t.seq[t.round - 1] += 'c';
      t.player = 1 - p;
      child = LeducAfter(b, t);
    } else {
      t.stakes += t.round == 1 ? 2 : 4;
      t.contrib[p] = t.stakes;
      ++t.raises;
      t.calls = 0;
      t.seq[t.round - 1] += 'r';
      t.player = 1 - p;
      child = LeducAfter(b, t);
    }
    b->SetChild(node, static_cast<int>(i), child);
  }
  return node;
}

}  // namespace

TabularGame LeducPoker() {
  GameBuilder b;
  const double sixth[6] = {1.0 / 6, 1.0 / 6, 1.0 / 6, 1.0 / 6, 1.0 / 6, 1.0 / 6};
  const double fifth[5] = {0.2, 0.2, 0.2, 0.2, 0.2};
  const int root = b.AddChance(sixth);
  for (int c0 = 0; c0 < 6; ++c0) {
    const int deal1 = b.AddChance(fifth);
    b.SetChild(root, c0, deal1);
    int slot = 0;
    for (int c1 = 0; c1 < 6; ++c1) {
      if (c1 == c0) continue;
      LeducState s;
      s.cards[0] = c0;
      s.cards[1] = c1;
      b.SetChild(deal1, slot++, LeducBetting(&b, s));
    }
  }
  return b.Build(root);
}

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
