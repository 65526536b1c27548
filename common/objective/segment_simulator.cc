#include "common/objective/segment_simulator.h"

#include "common/core/error.h"

namespace gtos::objective {

RaceSegmentSimulator::RaceSegmentSimulator(Race* race, const ObjectiveSpace* space, const RolloutConfig& rollout)
    : race_(race), space_(space), rollout_(rollout) {
  GTOS_CHECK(race_ && space_, "race and objective space are required");
  const opt::Archive& population = space_->population().archive;
  if (population.size() == 0) throw Error("enumerate: the population is empty (run the synthesize stage first)");
  if (population.records().front().theta.size() != static_cast<std::size_t>(AgentParams::kDim)) {
    throw Error("enumerate: population genomes have " + std::to_string(population.records().front().theta.size()) +
                " parameters, the planner needs " + std::to_string(AgentParams::kDim));
  }
}

game::SegmentOutcome<RaceSnapshot> RaceSegmentSimulator::Simulate(const RaceSnapshot& from,
                                                                  const game::ObjectivePoint& v_ego,
                                                                  const game::ObjectivePoint& v_opp,
                                                                  double seconds) {
  RolloutConfig cfg = rollout_;
  cfg.duration = seconds;
  cfg.stop_at_collision = true;
  cfg.record_every = 0;
  const AgentParams agents[2] = {InverseMap(v_ego), InverseMap(v_opp)};
  const RolloutResult r = race_->Run(from, agents, cfg);
  game::SegmentOutcome<RaceSnapshot> out;
  out.snapshot = r.end;
  out.progress_ego = r.end.start_offset[0] + r.end.world.cars[0].progress;
  out.progress_opp = r.end.start_offset[1] + r.end.world.cars[1].progress;
  out.collision = r.cars[0].collision || r.cars[1].collision;
  return out;
}

}  // namespace gtos::objective
