#include "common/objective/inverse_map.h"

namespace gtos::objective {

AgentParams ThetaOf(const opt::GenomeRecord& record) {
  AgentParams a;
  for (int i = 0; i < AgentParams::kDim; ++i) a.theta[i] = record.theta[static_cast<std::size_t>(i)];
  return a;
}

AgentParams InverseMap(const opt::Archive& population, const game::ObjectivePoint& v) {
  return ThetaOf(population[population.Nearest(opt::Point2{v.v[0], v.v[1]})]);
}

}  // namespace gtos::objective
