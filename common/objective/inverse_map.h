// F⁻¹: from a point V of the Objective Space back to a planner θ (DESIGN §1). Shared by the
// enumeration (every segment of a game tree) and the online racer (every decision).
#pragma once

#include "common/game/objective_game.h"
#include "common/opt/archive.h"
#include "common/planner/agent.h"

namespace gtos::objective {

// The planner parameters of a population record.
AgentParams ThetaOf(const opt::GenomeRecord& record);
// F⁻¹(v): the θ of the population record whose V is nearest to v.
AgentParams InverseMap(const opt::Archive& population, const game::ObjectivePoint& v);

}  // namespace gtos::objective
