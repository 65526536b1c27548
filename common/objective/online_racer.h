// The online race of DESIGN §1: the ego moves in the Objective Space by the argmax of the regret
// model's prediction (the game-theoretic agent, "GT"), or keeps its start policy ("non-GT").
//
// A race has the shape of the offline game (enumerate section): m segments of T/m seconds.
// Segment 0 is played with the start policies (the ego observes the opponent). Before each later
// segment l + 1 (decision level l ∈ [0, m − 1)) the GT ego
//   - locates the opponent in V from its last segment: the measured basis functions (f_agg
//     scaled from the segment's length to the population's evaluation length — f_agg is a
//     progress difference, it grows with the time it is measured over; f_res is a mean), then
//     the nearest population point's V (the opponent's V history holds located V's, as the
//     offline game's holds population V's);
//   - writes the feature rows of its 2k actions (common/game/features.h: its own commanded V's,
//     the located opponent V's, the gaps after each played segment) and takes the argmax of the
//     predicted regret (first on ties);
//   - moves its V by that action and switches its planner to F⁻¹(V) (nearest population point).
// A collision ends the race. The result is the final gap s_ego − s_opp (start offsets counted):
// the ego wins when it is positive.
//
// Everything is a pure function of (start snapshot, policies, model): the race client's results
// do not depend on where it runs.
#pragma once

#include <array>
#include <vector>

#include "common/game/features.h"
#include "common/game/objective_game.h"
#include "common/nn/model_file.h"
#include "common/opt/archive.h"
#include "common/planner/rollout.h"

namespace gtos::objective {

struct OnlineRaceConfig {
  game::ObjectiveGameConfig game;     // m, k, ε, T (T/m per segment)
  double population_segment_s = 8.0;  // the population's V were measured over segments this long
  RolloutConfig rollout;              // lidar_hz, tau_max, record_every (duration and stops are set
                                      // per segment)
};

struct OnlineRaceResult {
  double gap_m = 0.0;       // s_ego − s_opp at the end (start offsets counted)
  bool collision = false;   // the race ended early in a collision
  int segments_played = 0;
  std::vector<int> actions;                       // the ego's action before each segment ≥ 1
  std::vector<game::ObjectivePoint> ego_v;        // the ego's V in each played segment
  std::vector<game::ObjectivePoint> opp_located;  // the opponent's located V after each segment
  std::vector<std::vector<float>> predicted;      // GT: the predicted regrets of each decision
  std::vector<double> segment_end_s;              // race time at the end of each played segment
  // Poses every rollout.record_every steps (none when it is 0), both cars, over the whole race.
  std::array<std::vector<PoseSample>, kMaxCars> trajectories;
  bool win() const { return gap_m > 0.0; }
};

class OnlineRacer {
 public:
  // population: P_all (F⁻¹ and the locating); predictor: the regret model, or null for the
  // non-GT ego. The model's input width must be the layout's (checked).
  OnlineRacer(Race* race, const opt::Archive* population, const OnlineRaceConfig& config, nn::Predictor* predictor);

  // One race from `start` (car 0 = the ego, car 1 = the opponent): the ego starts at V ego_v0
  // (its policy F⁻¹(ego_v0)); the opponent keeps the policy `opp` throughout, or, when
  // `opp_pursuit` is set, is driven by that pure pursuit (a planner of another kind).
  // `observer` (may be empty) sees every simulator step.
  OnlineRaceResult Run(const RaceSnapshot& start, const game::ObjectivePoint& ego_v0, const AgentParams& opp,
                       const StepObserver& observer = {}, const PurePursuit* opp_pursuit = nullptr);

 private:
  int Decide(int level, const OnlineRaceResult& r, const std::vector<double>& gaps, std::vector<float>* predicted);

  Race* race_;
  const opt::Archive* population_;
  OnlineRaceConfig config_;
  nn::Predictor* predictor_;
  game::FeatureLayout layout_;
  std::vector<float> rows_, out_;
};

}  // namespace gtos::objective
