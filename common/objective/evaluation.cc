#include "common/objective/evaluation.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/core/error.h"
#include "common/core/random.h"

namespace gtos::objective {

std::vector<Scenario> MakeScenarios(const ScenarioOptions& config, const RaceLine& line) {
  const double length = line.line.length();
  std::vector<Scenario> out(static_cast<std::size_t>(config.count));
  for (int j = 0; j < config.count; ++j) {
    Rng rng(DeriveSeed(config.stage_seed, static_cast<std::uint64_t>(j)));
    Scenario& sc = out[static_cast<std::size_t>(j)];
    for (int i = 0; i < AgentParams::kDim; ++i) {
      sc.opponent.theta[i] = rng.Uniform(AgentParams::Lower(i), AgentParams::Upper(i));
    }
    sc.ego_s = rng.Uniform(0.0, length);
    const double gap = rng.Uniform(config.gap_min_m, config.gap_max_m);
    sc.opp_offset = rng.Uniform() < 0.5 ? gap : -gap;
    const double opp_s = std::fmod(sc.ego_s + sc.opp_offset + length, length);
    sc.ego_v = std::min(config.start_speed_mps, line.SpeedAt(sc.ego_s));
    sc.opp_v = std::min(config.start_speed_mps, line.SpeedAt(opp_s));
    sc.sim_seed = rng.NextU64();
  }
  return out;
}

std::array<double, 2> BonusedV(const ScenarioOutcome& o, const BonusWeights& w) {
  const double mag = std::abs(o.f_agg);
  double agg = o.f_agg, res = o.f_res;
  if (o.overtake) agg += w.overtake_agg * mag;
  if (o.crash_opponent) {
    agg += w.crash_agg * mag;
    res += w.crash_res;
  }
  return {agg, res};
}

GenomeScore Score(const EvalResult& result, const BonusWeights& w) {
  GenomeScore s;
  const std::size_t n = result.outcomes.size();
  if (n == 0) throw Error("evaluation: a result without scenarios (genome " + std::to_string(result.genome) + ")");
  int crashes = 0, overtakes = 0;
  for (const ScenarioOutcome& o : result.outcomes) {
    const std::array<double, 2> v = BonusedV(o, w);
    s.v[0] += v[0];
    s.v[1] += v[1];
    crashes += o.crash ? 1 : 0;
    overtakes += o.overtake ? 1 : 0;
  }
  const double dn = static_cast<double>(n);
  s.v[0] /= dn;
  s.v[1] /= dn;
  s.crash_rate = crashes / dn;
  s.overtake_rate = overtakes / dn;
  return s;
}

Evaluator::Evaluator(const EvalContext& context)
    : ctx_(&context), race_(*context.track, *context.line, *context.lut, context.vehicle) {}

EvalResult Evaluator::Evaluate(const EvalTask& task) {
  if (task.run_seed != ctx_->run_seed) {
    throw Error("evaluation: task of run seed " + std::to_string(task.run_seed) + " on a scenario set of seed " +
                std::to_string(ctx_->run_seed));
  }
  EvalResult r;
  r.generation = task.generation;
  r.genome = task.genome;
  r.outcomes.reserve(task.scenarios.size());
  const RaceLine& line = *ctx_->line;
  const double length = line.line.length();
  for (int j : task.scenarios) {
    if (j < 0 || j >= static_cast<int>(ctx_->scenarios.size())) {
      throw Error("evaluation: scenario index " + std::to_string(j) + " outside the scenario set of " +
                  std::to_string(ctx_->scenarios.size()));
    }
    const Scenario& sc = ctx_->scenarios[static_cast<std::size_t>(j)];
    const double opp_s = std::fmod(sc.ego_s + sc.opp_offset + length, length);
    const CarStart starts[2] = {Race::OnLine(line, sc.ego_s, 0.0, sc.ego_v),
                                Race::OnLine(line, opp_s, 0.0, sc.opp_v)};
    const RaceSnapshot s0 = race_.Start(starts, sc.sim_seed);
    const AgentParams agents[2] = {task.theta, sc.opponent};
    const RolloutResult rr = race_.Run(s0, agents, ctx_->rollout);
    const CarOutcome& ego = rr.cars[0];
    ScenarioOutcome o;
    o.f_agg = ego.f_agg;
    o.f_res = ego.f_res;
    o.crash = ego.collision;
    o.crash_opponent = ego.collision && ego.collision_kind == CollisionKind::kCar;
    o.overtake = ego.overtakes > 0;
    r.outcomes.push_back(o);
  }
  return r;
}

}  // namespace gtos::objective
