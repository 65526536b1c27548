// The racing simulator behind the game's SegmentSimulator concept (common/game/objective_game.h):
// a segment is an 8-s head-to-head rollout from a RaceSnapshot in which each car is driven by
// the planner F⁻¹(V) (inverse_map.h).
#pragma once

#include "common/game/objective_game.h"
#include "common/objective/inverse_map.h"
#include "common/opt/archive.h"
#include "common/planner/rollout.h"

namespace gtos::objective {

class RaceSegmentSimulator {
 public:
  using Snapshot = RaceSnapshot;

  // `race` and `population` are used, not owned; `rollout` sets LiDAR rate, tau_max, ... (its
  // duration is replaced by each segment's length).
  RaceSegmentSimulator(Race* race, const opt::Archive* population, const RolloutConfig& rollout);

  game::SegmentOutcome<RaceSnapshot> Simulate(const RaceSnapshot& from, const game::ObjectivePoint& v_ego,
                                              const game::ObjectivePoint& v_opp, double seconds);

  // F⁻¹(V): the planner of the population point nearest to V.
  AgentParams InverseMap(const game::ObjectivePoint& v) const;

 private:
  Race* race_;
  const opt::Archive* population_;
  RolloutConfig rollout_;
};

static_assert(game::SegmentSimulator<RaceSegmentSimulator>);

}  // namespace gtos::objective
