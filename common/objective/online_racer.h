// The online race (docs/method.md#the-online-racer): the ego moves in the Objective Space by the
// argmax of the regret
// model's prediction (the game-theoretic agent, "GT"), or keeps its start policy ("non-GT").
//
// A race is decisions + 1 segments of T/m seconds (the game's segment length). Segment 0 is
// played with the start policies (the ego observes the opponent). Before each later segment
// l + 1 (decision level l) the GT ego
//   - locates the opponent in V from its last segment: the measured basis functions (f_agg
//     scaled from the segment's length to the population's evaluation length — f_agg is a
//     progress difference, it grows with the time it is measured over; f_res is a mean), then
//     the inverse set's nearest point's V (ObjectiveSpace::Locate; the opponent's V history
//     holds located V's, as the offline game's holds population V's);
//   - writes the feature rows of its 2k actions (common/game/features.h: its own commanded V's,
//     the located opponent V's, and the gaps or the opponent's previous move) and takes the
//     argmax of the predicted regret (first on ties);
//   - moves its V by that action and switches its planner to F⁻¹(V).
// The opponent is a lattice planner of a fixed θ, a planner of another kind (pure pursuit, the
// Frenet planner), or a game-theoretic racer of its own (its population, scales and model), which
// decides the same way from its side. A collision ends the race. The result is the gap
// s_ego − s_opp (start offsets counted) at the end of every segment played: the ego wins a race
// of d decisions when the gap after segment d is positive.
//
// Everything is a pure function of (start snapshot, policies, models): the race client's results
// do not depend on where it runs.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "common/game/features.h"
#include "common/game/objective_game.h"
#include "common/nn/model_file.h"
#include "common/objective/space.h"
#include "common/planner/rollout.h"

namespace gtos::objective {

struct OnlineRaceConfig {
  game::ObjectiveGameConfig game;     // m, k, ε, T (T/m per segment)
  game::FeatureKind features = game::FeatureKind::kPaper;
  int decisions = 0;                  // per race (segments: decisions + 1); 0: m − 1 (the tree's shape)
  double population_segment_s = 8.0;  // the population's V were measured over segments this long
  RolloutConfig rollout;              // lidar_hz, tau_max, record_every (duration and stops are set
                                      // per segment)
  int Decisions() const { return decisions > 0 ? decisions : game.num_segments - 1; }
};

// A game-theoretic decision maker: its Objective Space and regret model (both not owned).
struct GtPolicy {
  const ObjectiveSpace* space = nullptr;
  nn::Predictor* predictor = nullptr;  // null: keeps its start V (the non-GT agent)...
  int fixed_action = -1;               // ... or, when >= 0, takes this action at every decision
                                       // (a control: a trivially moving ego)
};

// Who drives the opponent (car 1); the first that is set.
struct OpponentSpec {
  AgentParams theta;                      // a lattice planner of this θ (the default)
  const PurePursuit* pursuit = nullptr;   // pure pursuit of its own line, blind to the ego
  const FrenetPlanner* frenet = nullptr;  // the Frenet-frame sampling planner
  GtPolicy racer;                         // a racer: its planner F⁻¹(V) in its own space
  game::ObjectivePoint racer_v0;          // the racer's start V (its space's units)
};

// One car's side of a race (the ego's, and a racer opponent's).
struct RacerTrace {
  std::vector<int> actions;                       // before each segment ≥ 1
  std::vector<game::ObjectivePoint> v;            // commanded V in each played segment
  std::vector<int> inverse_ids;                   // the population point F⁻¹ chose in each segment
  std::vector<game::ObjectivePoint> opp_located;  // the other car's located V after each segment
  std::vector<std::vector<float>> predicted;      // the predicted regrets of each decision
};

struct OnlineRaceResult {
  double gap_m = 0.0;       // s_ego − s_opp at the end (start offsets counted)
  bool collision = false;   // the race ended early in a collision
  int segments_played = 0;
  std::vector<double> segment_gap;    // the gap at the end of each played segment
  std::vector<double> segment_end_s;  // race time at the end of each played segment
  RacerTrace ego, opp;                // opp: filled for a racer opponent (its located = the ego)
  // Poses every rollout.record_every steps (none when it is 0), both cars, over the whole race.
  std::array<std::vector<PoseSample>, kMaxCars> trajectories;
  bool win() const { return gap_m > 0.0; }
  // The outcome of the same race cut after `decisions` decisions (segment `decisions`): its gap,
  // or the final gap when the race ended (in a collision) before it.
  double GapAfter(int decisions) const;
  bool CollisionBy(int decisions) const;  // the race ended in a collision within those segments
};

// "f_agg+eps", "f_agg-eps", ... (common/game/objective_game.h).
using game::ActionName;
// One line for decision k of a trace: the located opponent, the action, the new V and planner.
std::string DecisionCaption(const RacerTrace& trace, std::size_t k);

class OnlineRacer {
 public:
  // ego: the ego's space and model (a null predictor: the non-GT ego). The model's input width
  // must be the layout's (checked).
  OnlineRacer(Race* race, const GtPolicy& ego, const OnlineRaceConfig& config);

  // One race from `start` (car 0 = the ego, car 1 = the opponent): the ego starts at V ego_v0.
  // `observer` (may be empty) sees every simulator step.
  OnlineRaceResult Run(const RaceSnapshot& start, const game::ObjectivePoint& ego_v0, const OpponentSpec& opp,
                       const StepObserver& observer = {});

  const OnlineRaceConfig& config() const { return config_; }

 private:
  int Decide(const GtPolicy& p, int level, const RacerTrace& self, const std::vector<double>& gaps,
             std::vector<float>* predicted);

  Race* race_;
  GtPolicy ego_;
  OnlineRaceConfig config_;
  game::FeatureLayout layout_;
  std::vector<float> rows_, out_;
};

// The opponent's move between two located V's, as a game action: the axis and sign of the
// larger change (in units of ε), or -1 when it did not move (the paper layout's one-hot).
int InferredAction(const game::ObjectivePoint& before, const game::ObjectivePoint& after,
                   const game::ObjectiveGameConfig& game);

}  // namespace gtos::objective
