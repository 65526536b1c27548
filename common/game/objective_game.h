// The Objective-Space game of GTOS (docs/method.md#the-game, issue 6), independent of the
// simulator.
//
// Model. The root is a pair (V_ego ∈ P_DPP1, V_opp ∈ P_DPP2) and the race start. The race is m
// segments of T/m seconds. Segment 0 is played with the root V's; before each later segment
// (m − 1 decision points) both players simultaneously pick one of 2k actions, each moving
// their own V by ±ε on one Objective-Space axis:
//     action a ∈ [0, 2k): axis a / 2, +ε for even a, −ε for odd a
// (k = 2: 0 = f_agg+ε, 1 = f_agg−ε, 2 = f_res+ε, 3 = f_res−ε), and the planner switches to
// F⁻¹(V_new) (the simulator's business). A joint action is j = a_ego · 2k + a_opp, J = 4k²
// of them. Each player sees all earlier joint actions (hence both V histories), not the other's
// simultaneous move. Terminal utility to the ego: s_ego − s_opp at the end of segment m − 1
// (zero-sum); 0 to both if a collision ends the game in any segment (the subtree below is not
// played).
//
// Segment nodes. The segment played after l joint actions j_1..j_l (level l ∈ [0, m)) has the
// index LevelOffset(l) + code, code = Σ_i j_i · J^(l−i) (j_1 most significant), LevelOffset(l) =
// (J^l − 1)/(J − 1): level-order, lexicographic in the joint-action history. For m = 4, k = 2
// that is 1 + 16 + 256 + 4,096 = 4,369 segments; leaves are the 4,096 games.
//
// Enumeration. EnumerateTree plays each segment node once, from a copy of its parent's end
// snapshot (prefix sharing); EnumerateTreeNaive replays every game from the start (the
// reference, 16,384 segments for m = 4, k = 2). EnumerateSubtree plays one task: the root
// segment and the whole subtree below one first joint action (so a task needs nothing but the
// start snapshot and its index; the root segment is replayed by every task, 15 extra segments
// for J = 16); MergeSubtrees places the tasks' records by index, so the merged tree is bitwise
// the monolithic one whatever the order or the machine the tasks ran on (given a deterministic
// simulator).
#pragma once

#include <array>
#include <concepts>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/core/error.h"
#include "common/game/cfr.h"
#include "common/game/tabular_game.h"

namespace gtos::game {

inline constexpr int kMaxObjectives = 4;

// A point of the Objective Space; only the first k coordinates are used.
struct ObjectivePoint {
  std::array<double, kMaxObjectives> v{};
  bool operator==(const ObjectivePoint&) const = default;
};

struct ObjectiveGameConfig {
  int num_segments = 4;     // m: segments per game (m − 1 decision points)
  int num_objectives = 2;   // k: Objective-Space axes (2k actions)
  double step = 1.0;        // ε: how far an action moves V
  double horizon_s = 32.0;  // T: seconds per game (T/m = 8 s per segment)

  // Throws gtos::Error naming the field. Limits: 1 <= m <= 6, 1 <= k <= kMaxObjectives,
  // ε > 0, T > 0 and J^(m−1) <= 2^24 games per tree.
  void Validate() const;

  int num_decisions() const { return num_segments - 1; }
  int num_actions() const { return 2 * num_objectives; }
  int num_joint_actions() const { return num_actions() * num_actions(); }
  double segment_seconds() const { return horizon_s / num_segments; }
  std::int64_t NodesAtLevel(int level) const;  // J^level
  std::int64_t LevelOffset(int level) const;   // Σ_{l<level} J^l
  std::int64_t num_segment_nodes() const { return LevelOffset(num_segments); }
  std::int64_t num_games() const { return NodesAtLevel(num_segments - 1); }
};

// V moved by action a.
ObjectivePoint ApplyAction(const ObjectivePoint& v, int action, const ObjectiveGameConfig& config);
// "f_agg+eps", "f_agg-eps", "f_res+eps", "f_res-eps" (the action order above, k = 2), "none".
const char* ActionName(int action);

// What a simulator returns for one segment. progress_*: Frenet progress (metres) of each car
// since the race start, at the end of the segment (cumulative, including any start offset);
// collision: a collision happened during the segment (the game ends).
template <class Snapshot>
struct SegmentOutcome {
  Snapshot snapshot;
  double progress_ego = 0.0;
  double progress_opp = 0.0;
  bool collision = false;
};

// The interface the enumerator needs: a copyable snapshot of everything that evolves (world
// state, planner memory, generators) and a deterministic segment step from a snapshot with the
// two players' V's. The real implementation (racing simulator + planners + F⁻¹) lives
// elsewhere; SyntheticSegmentSimulator (synthetic_simulator.h) is an analytic one for tests.
template <class S>
concept SegmentSimulator =
    std::copyable<typename S::Snapshot> &&
    requires(S& sim, const typename S::Snapshot& from, const ObjectivePoint& v, double seconds) {
      { sim.Simulate(from, v, v, seconds) } -> std::same_as<SegmentOutcome<typename S::Snapshot>>;
    };

enum class SegmentStatus : std::uint8_t {
  kNotPlayed = 0,  // below a collision
  kPlayed = 1,
  kCollision = 2,  // played, and a collision ended the game in it
};

// Result of enumerating one tree: per segment node (indexing above).
struct EnumeratedTree {
  ObjectiveGameConfig config;
  ObjectivePoint v_ego0, v_opp0;
  std::vector<double> progress_ego;
  std::vector<double> progress_opp;
  std::vector<SegmentStatus> status;
  std::int64_t segments_simulated = 0;

  void Init(const ObjectiveGameConfig& c, const ObjectivePoint& ego0, const ObjectivePoint& opp0);
  // Bitwise equality of the records (not of segments_simulated).
  bool SameRecords(const EnumeratedTree& other) const;
};

// One task's share: the root segment (index 0) and the subtree below first joint action
// `first_joint` (level l ≥ 1: indices LevelOffset(l) + first_joint·J^(l−1) + [0, J^(l−1))),
// one record per full-tree segment index listed in `nodes`. Plain numbers only, so that a
// coordinator can ship it (its IDL type is not defined here).
struct SubtreeResult {
  int first_joint = -1;
  std::vector<std::int64_t> nodes;  // full-tree segment node indices, ascending
  std::vector<double> progress_ego;
  std::vector<double> progress_opp;
  std::vector<SegmentStatus> status;
  std::int64_t segments_simulated = 0;
};

// The V's of both players along a joint-action history: ego[s], opp[s] for s ∈ [0, level]
// are the V's played in segment s of the segment node (level, code).
void VHistory(const ObjectiveGameConfig& config, const ObjectivePoint& ego0, const ObjectivePoint& opp0, int level,
              std::int64_t code, std::span<ObjectivePoint> ego, std::span<ObjectivePoint> opp);
// The joint actions j_1..j_level of a segment node's code.
void DecodeJointActions(const ObjectiveGameConfig& config, int level, std::int64_t code, std::span<int> joint);

namespace internal {

template <SegmentSimulator Sim>
void Visit(Sim& sim, const typename Sim::Snapshot& from, int level, std::int64_t code, const ObjectivePoint& ve,
           const ObjectivePoint& vo, EnumeratedTree* out, int only_first_joint) {
  const ObjectiveGameConfig& c = out->config;
  const auto r = sim.Simulate(from, ve, vo, c.segment_seconds());
  ++out->segments_simulated;
  const std::int64_t idx = c.LevelOffset(level) + code;
  out->progress_ego[idx] = r.progress_ego;
  out->progress_opp[idx] = r.progress_opp;
  out->status[idx] = r.collision ? SegmentStatus::kCollision : SegmentStatus::kPlayed;
  if (r.collision || level == c.num_segments - 1) return;
  const int na = c.num_actions();
  for (int j = 0; j < c.num_joint_actions(); ++j) {
    if (level == 0 && only_first_joint >= 0 && j != only_first_joint) continue;
    Visit(sim, r.snapshot, level + 1, code * c.num_joint_actions() + j, ApplyAction(ve, j / na, c),
          ApplyAction(vo, j % na, c), out, only_first_joint);
  }
}

SubtreeResult ExtractSubtree(const EnumeratedTree& tree, int first_joint);

}  // namespace internal

// Prefix-shared enumeration of the whole tree (num_segment_nodes() segments without collisions).
template <SegmentSimulator Sim>
EnumeratedTree EnumerateTree(Sim& sim, const typename Sim::Snapshot& start, const ObjectivePoint& v_ego0,
                             const ObjectivePoint& v_opp0, const ObjectiveGameConfig& config) {
  config.Validate();
  EnumeratedTree t;
  t.Init(config, v_ego0, v_opp0);
  internal::Visit(sim, start, 0, 0, v_ego0, v_opp0, &t, -1);
  return t;
}

// Reference: every game replayed from `start` (m · num_games() segments without collisions).
template <SegmentSimulator Sim>
EnumeratedTree EnumerateTreeNaive(Sim& sim, const typename Sim::Snapshot& start, const ObjectivePoint& v_ego0,
                                  const ObjectivePoint& v_opp0, const ObjectiveGameConfig& config) {
  config.Validate();
  EnumeratedTree t;
  t.Init(config, v_ego0, v_opp0);
  const int m = config.num_segments;
  const int nj = config.num_joint_actions();
  std::vector<int> joint(m > 1 ? m - 1 : 1);
  for (std::int64_t leaf = 0; leaf < config.num_games(); ++leaf) {
    DecodeJointActions(config, m - 1, leaf, joint);
    typename Sim::Snapshot s = start;
    ObjectivePoint ve = v_ego0, vo = v_opp0;
    std::int64_t code = 0;
    for (int level = 0; level < m; ++level) {
      if (level > 0) {
        const int j = joint[level - 1];
        code = code * nj + j;
        ve = ApplyAction(ve, j / config.num_actions(), config);
        vo = ApplyAction(vo, j % config.num_actions(), config);
      }
      auto r = sim.Simulate(s, ve, vo, config.segment_seconds());
      ++t.segments_simulated;
      const std::int64_t idx = config.LevelOffset(level) + code;
      t.progress_ego[idx] = r.progress_ego;
      t.progress_opp[idx] = r.progress_opp;
      t.status[idx] = r.collision ? SegmentStatus::kCollision : SegmentStatus::kPlayed;
      if (r.collision) break;
      s = std::move(r.snapshot);
    }
  }
  return t;
}

// One task: the root segment and the subtree below first joint action `first_joint`.
template <SegmentSimulator Sim>
SubtreeResult EnumerateSubtree(Sim& sim, const typename Sim::Snapshot& start, const ObjectivePoint& v_ego0,
                               const ObjectivePoint& v_opp0, const ObjectiveGameConfig& config, int first_joint) {
  config.Validate();
  if (first_joint < 0 || first_joint >= config.num_joint_actions() || config.num_segments < 2) {
    throw Error("subtree task: first_joint " + std::to_string(first_joint) + " out of range [0, " +
                std::to_string(config.num_joint_actions()) + ") (or m < 2); use a task index below 4k^2");
  }
  EnumeratedTree t;
  t.Init(config, v_ego0, v_opp0);
  internal::Visit(sim, start, 0, 0, v_ego0, v_opp0, &t, first_joint);
  SubtreeResult r = internal::ExtractSubtree(t, first_joint);
  r.segments_simulated = t.segments_simulated;
  return r;
}

// Places every task's records; tasks may come in any order but each first joint action exactly
// once. The root record must be bitwise identical in all tasks (GTOS_CHECK).
EnumeratedTree MergeSubtrees(const ObjectiveGameConfig& config, const ObjectivePoint& v_ego0,
                             const ObjectivePoint& v_opp0, std::span<const SubtreeResult> tasks);

// The sequentialized two-player game of an enumerated tree, with the metadata that ties its
// infosets back to the Objective-Space history.
struct ObjectiveGame {
  TabularGame game;
  ObjectiveGameConfig config;
  ObjectivePoint v_ego0, v_opp0;
  // Per infoset: decision level l ∈ [0, m − 1) (the decision before segment l + 1) and the
  // segment node (level l, code) whose end is the decision point.
  std::vector<int> infoset_level;
  std::vector<std::int64_t> infoset_segment_node;
  std::vector<std::int64_t> infoset_code;
  // Per segment node (indexing above): s_ego − s_opp at its end (Frenet progress, metres; the
  // race state both players observe), 0 where it was not played.
  std::vector<double> segment_gap;
};

// Game nodes: a played, collision-free segment node at level l < m − 1 becomes a player-0
// decision (its own infoset), whose 2k children are player-1 decisions sharing one infoset
// (player 1 does not see player 0's simultaneous move); player 1's action a_opp after player
// 0's a_ego leads to segment node (l + 1, code · J + a_ego · 2k + a_opp). Leaves (l = m − 1)
// are terminals with s_ego − s_opp; collided segment nodes are terminals with 0. Infoset ids
// follow the depth-first order of the segment nodes (player 0's before player 1's at a node);
// infoset names are "p<player>/<level>/<code>".
ObjectiveGame BuildObjectiveGame(const EnumeratedTree& tree);

// The training target for (infoset I, action a) — the converged regret, normalized:
//     target(I, a) = Σ_t r^t(I, a) / Σ_t π_{-p}^{σ^t}(I)
// the sum of the instantaneous counterfactual regrets over the run (unclipped, also under CFR+)
// divided by the sum of the counterfactual reaches of I, π_{-p}(I) = Σ_{h∈I} π_{-p}(h). It is
// in utility units (metres): the reach-weighted average over the run of how much better a did
// than the current policy at I, comparable across depths (an infoset's regret is otherwise
// scaled by how likely the opponent is to reach it). At the root infosets π_{-p}(I) = 1 every
// iteration, so it is R^T(I, a)/T, which tends to u(a, σ*_{-p}) − v* (0 on the equilibrium's
// support, < 0 off it). The acting policy of the approximator takes the argmax
// (docs/method.md#the-regret-model: the regret clipped at 0 when acting).
struct TreeSolution {
  SolveResult solve;
  std::vector<double> average_policy;  // flat (infoset, action)
  std::vector<double> target;          // flat (infoset, action), definition above
};

TreeSolution SolveObjectiveGame(const ObjectiveGame& game, const SolveOptions& options);
// Same definition from a solver's sums (exposed for tests).
std::vector<double> RegretTargets(const CfrSolver& solver);

}  // namespace gtos::game
