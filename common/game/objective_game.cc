#include "common/game/objective_game.h"

#include <cmath>
#include <cstring>
#include <string>

namespace gtos::game {

void ObjectiveGameConfig::Validate() const {
  if (num_segments < 1 || num_segments > 6) {
    throw Error("game.num_segments (m) must be in [1, 6] (got " + std::to_string(num_segments) + ")");
  }
  if (num_objectives < 1 || num_objectives > kMaxObjectives) {
    throw Error("game.num_objectives (k) must be in [1, " + std::to_string(kMaxObjectives) + "] (got " +
                std::to_string(num_objectives) + ")");
  }
  if (!(step > 0.0) || !std::isfinite(step)) throw Error("game.step (epsilon) must be > 0 (got " + std::to_string(step) + ")");
  if (!(horizon_s > 0.0) || !std::isfinite(horizon_s)) {
    throw Error("game.horizon_s (T) must be > 0 seconds (got " + std::to_string(horizon_s) + ")");
  }
  double games = 1.0;
  for (int l = 1; l < num_segments; ++l) games *= num_joint_actions();
  if (games > double(1 << 24)) {
    throw Error("game: (2k)^(2(m-1)) = " + std::to_string(games) + " games per tree exceeds 2^24; lower m or k");
  }
}

std::int64_t ObjectiveGameConfig::NodesAtLevel(int level) const {
  std::int64_t n = 1;
  for (int l = 0; l < level; ++l) n *= num_joint_actions();
  return n;
}

std::int64_t ObjectiveGameConfig::LevelOffset(int level) const {
  std::int64_t s = 0;
  for (int l = 0; l < level; ++l) s += NodesAtLevel(l);
  return s;
}

const char* ActionName(int action) {
  static const char* kNames[] = {"f_agg+eps", "f_agg-eps", "f_res+eps", "f_res-eps"};
  return action >= 0 && action < 4 ? kNames[action] : "none";
}

ObjectivePoint ApplyAction(const ObjectivePoint& v, int action, const ObjectiveGameConfig& config) {
  GTOS_CHECK(action >= 0 && action < config.num_actions(), "action out of range");
  ObjectivePoint out = v;
  out.v[action / 2] += (action % 2 == 0) ? config.step : -config.step;
  return out;
}

void DecodeJointActions(const ObjectiveGameConfig& config, int level, std::int64_t code, std::span<int> joint) {
  GTOS_CHECK(static_cast<int>(joint.size()) >= level, "DecodeJointActions: output too short");
  const int nj = config.num_joint_actions();
  for (int i = level - 1; i >= 0; --i) {
    joint[i] = static_cast<int>(code % nj);
    code /= nj;
  }
  GTOS_CHECK(code == 0, "DecodeJointActions: code out of range for the level");
}

void VHistory(const ObjectiveGameConfig& config, const ObjectivePoint& ego0, const ObjectivePoint& opp0, int level,
              std::int64_t code, std::span<ObjectivePoint> ego, std::span<ObjectivePoint> opp) {
  GTOS_CHECK(static_cast<int>(ego.size()) > level && static_cast<int>(opp.size()) > level, "VHistory: output too short");
  int joint[8];
  GTOS_CHECK(level <= 8, "VHistory: level too deep");
  DecodeJointActions(config, level, code, std::span<int>(joint, static_cast<std::size_t>(level)));
  ego[0] = ego0;
  opp[0] = opp0;
  for (int s = 1; s <= level; ++s) {
    ego[s] = ApplyAction(ego[s - 1], joint[s - 1] / config.num_actions(), config);
    opp[s] = ApplyAction(opp[s - 1], joint[s - 1] % config.num_actions(), config);
  }
}

void EnumeratedTree::Init(const ObjectiveGameConfig& c, const ObjectivePoint& ego0, const ObjectivePoint& opp0) {
  config = c;
  v_ego0 = ego0;
  v_opp0 = opp0;
  const auto n = static_cast<std::size_t>(c.num_segment_nodes());
  progress_ego.assign(n, 0.0);
  progress_opp.assign(n, 0.0);
  status.assign(n, SegmentStatus::kNotPlayed);
  segments_simulated = 0;
}

bool EnumeratedTree::SameRecords(const EnumeratedTree& o) const {
  auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
  };
  return same(progress_ego, o.progress_ego) && same(progress_opp, o.progress_opp) && status == o.status &&
         v_ego0 == o.v_ego0 && v_opp0 == o.v_opp0;
}

namespace internal {

SubtreeResult ExtractSubtree(const EnumeratedTree& t, int first_joint) {
  const ObjectiveGameConfig& c = t.config;
  SubtreeResult r;
  r.first_joint = first_joint;
  auto add = [&](std::int64_t idx) {
    r.nodes.push_back(idx);
    r.progress_ego.push_back(t.progress_ego[idx]);
    r.progress_opp.push_back(t.progress_opp[idx]);
    r.status.push_back(t.status[idx]);
  };
  add(0);
  for (int level = 1; level < c.num_segments; ++level) {
    const std::int64_t width = c.NodesAtLevel(level - 1);
    const std::int64_t base = c.LevelOffset(level) + first_joint * width;
    for (std::int64_t i = 0; i < width; ++i) add(base + i);
  }
  return r;
}

}  // namespace internal

EnumeratedTree MergeSubtrees(const ObjectiveGameConfig& config, const ObjectivePoint& v_ego0,
                             const ObjectivePoint& v_opp0, std::span<const SubtreeResult> tasks) {
  config.Validate();
  const int nj = config.num_joint_actions();
  if (static_cast<int>(tasks.size()) != nj) {
    throw Error("merge: got " + std::to_string(tasks.size()) + " subtree results, need one per first joint action (" +
                std::to_string(nj) + ")");
  }
  EnumeratedTree t;
  t.Init(config, v_ego0, v_opp0);
  std::vector<char> seen(nj, 0);
  for (const SubtreeResult& r : tasks) {
    if (r.first_joint < 0 || r.first_joint >= nj || seen[r.first_joint]) {
      throw Error("merge: subtree first_joint " + std::to_string(r.first_joint) +
                  " is out of range or duplicated; pass each task's result once");
    }
    seen[r.first_joint] = 1;
    GTOS_CHECK(r.nodes.size() == r.status.size() && r.nodes.size() == r.progress_ego.size() &&
                   r.nodes.size() == r.progress_opp.size() && !r.nodes.empty() && r.nodes[0] == 0,
               "malformed subtree result");
    t.segments_simulated += r.segments_simulated;
    for (std::size_t i = 0; i < r.nodes.size(); ++i) {
      const std::int64_t idx = r.nodes[i];
      GTOS_CHECK(idx >= 0 && idx < config.num_segment_nodes(), "subtree node index out of range");
      if (idx == 0 && t.status[0] != SegmentStatus::kNotPlayed) {
        GTOS_CHECK(std::memcmp(&t.progress_ego[0], &r.progress_ego[i], sizeof(double)) == 0 &&
                       std::memcmp(&t.progress_opp[0], &r.progress_opp[i], sizeof(double)) == 0 &&
                       t.status[0] == r.status[i],
                   "subtree tasks disagree on the root segment: the simulator is not deterministic");
        continue;
      }
      t.progress_ego[idx] = r.progress_ego[i];
      t.progress_opp[idx] = r.progress_opp[i];
      t.status[idx] = r.status[i];
    }
  }
  return t;
}

namespace {

struct GameBuild {
  const EnumeratedTree& tree;
  GameBuilder b;
  ObjectiveGame* out;

  int Node(int level, std::int64_t code) {
    const ObjectiveGameConfig& c = tree.config;
    const std::int64_t idx = c.LevelOffset(level) + code;
    const SegmentStatus st = tree.status[idx];
    GTOS_CHECK(st != SegmentStatus::kNotPlayed, "segment node " + std::to_string(idx) + " was never played");
    if (st == SegmentStatus::kCollision) return b.AddTerminal(0.0);
    if (level == c.num_segments - 1) return b.AddTerminal(tree.progress_ego[idx] - tree.progress_opp[idx]);
    const int na = c.num_actions();
    std::string name0 = "p0/";
    name0.append(std::to_string(level)).append("/").append(std::to_string(code));
    std::string name1 = name0;
    name1[1] = '1';
    const int inf0 = b.AddInfoset(0, na, std::move(name0));
    const int inf1 = b.AddInfoset(1, na, std::move(name1));
    for (int rep = 0; rep < 2; ++rep) {  // inf0 and inf1 (ids inf0, inf0 + 1)
      out->infoset_level.push_back(level);
      out->infoset_segment_node.push_back(idx);
      out->infoset_code.push_back(code);
    }
    GTOS_CHECK(inf1 == inf0 + 1, "infoset ids not consecutive");
    const int n0 = b.AddDecision(inf0);
    for (int ae = 0; ae < na; ++ae) {
      const int n1 = b.AddDecision(inf1);
      b.SetChild(n0, ae, n1);
      for (int ao = 0; ao < na; ++ao) b.SetChild(n1, ao, Node(level + 1, code * c.num_joint_actions() + ae * na + ao));
    }
    return n0;
  }
};

}  // namespace

ObjectiveGame BuildObjectiveGame(const EnumeratedTree& tree) {
  tree.config.Validate();
  GTOS_CHECK(static_cast<std::int64_t>(tree.status.size()) == tree.config.num_segment_nodes(),
             "enumerated tree has the wrong size");
  ObjectiveGame g;
  g.config = tree.config;
  g.v_ego0 = tree.v_ego0;
  g.v_opp0 = tree.v_opp0;
  g.segment_gap.resize(tree.status.size());
  for (std::size_t i = 0; i < tree.status.size(); ++i) {
    g.segment_gap[i] = tree.status[i] == SegmentStatus::kNotPlayed ? 0.0 : tree.progress_ego[i] - tree.progress_opp[i];
  }
  GameBuild gb{tree, GameBuilder{}, &g};
  const int root = gb.Node(0, 0);
  g.game = gb.b.Build(root);
  GTOS_CHECK(static_cast<int>(g.infoset_level.size()) == g.game.num_infosets(), "infoset metadata mismatch");
  return g;
}

std::vector<double> RegretTargets(const CfrSolver& solver) {
  const TabularGame& game = solver.game();
  const auto raw = solver.instantaneous_regret_sum();
  const auto reach = solver.counterfactual_reach_sum();
  std::vector<double> t(game.num_infoset_actions(), 0.0);
  for (int i = 0; i < game.num_infosets(); ++i) {
    const double denom = reach[i];
    for (int a = 0; a < game.infoset_num_actions(i); ++a) {
      const int k = game.infoset_offset(i) + a;
      t[k] = denom > 0.0 ? raw[k] / denom : 0.0;
    }
  }
  return t;
}

TreeSolution SolveObjectiveGame(const ObjectiveGame& game, const SolveOptions& options) {
  CfrSolver solver(game.game, options.cfr);
  TreeSolution s;
  s.solve = SolveToConvergence(&solver, options);
  s.average_policy = solver.AveragePolicy();
  s.target = RegretTargets(solver);
  return s;
}

}  // namespace gtos::game
