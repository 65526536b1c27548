// The racing simulator behind the game's SegmentSimulator concept (common/game/objective_game.h):
// a segment is an 8-s head-to-head rollout from a RaceSnapshot in which each car is driven by
// the planner F⁻¹(V) of the run's Objective Space (space.h).
#pragma once

#include "common/game/objective_game.h"
#include "common/objective/space.h"
#include "common/planner/rollout.h"

namespace gtos::objective {

class RaceSegmentSimulator {
 public:
  using Snapshot = RaceSnapshot;

  // `race` and `space` are used, not owned; `rollout` sets LiDAR rate, tau_max, ... (its
  // duration is replaced by each segment's length).
  RaceSegmentSimulator(Race* race, const ObjectiveSpace* space, const RolloutConfig& rollout);

  game::SegmentOutcome<RaceSnapshot> Simulate(const RaceSnapshot& from, const game::ObjectivePoint& v_ego,
                                              const game::ObjectivePoint& v_opp, double seconds);

  // F⁻¹(V): the planner of the inverse set's point nearest to V.
  AgentParams InverseMap(const game::ObjectivePoint& v) const { return space_->InverseMap(v); }

 private:
  Race* race_;
  const ObjectiveSpace* space_;
  RolloutConfig rollout_;
};

static_assert(game::SegmentSimulator<RaceSegmentSimulator>);

}  // namespace gtos::objective
