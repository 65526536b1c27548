// Genome evaluation for population synthesis (issue 5, docs/method.md#population-synthesis).
//
// A run has one fixed scenario set, drawn from the run seed (identical for every generation and
// genome): scenario j = a random opponent θ (uniform in the planner box) and a random track
// section (the ego at a uniform arc length of the planner line, the opponent a few metres ahead
// or behind, see ScenarioOptions), with its own simulator seed. A genome plays each scenario
// for segment_s seconds as car 0; its Objective-Space point V is the mean over scenarios of the
// rollout's (f_agg, f_res) after the exploration bonus.
//
// The unit of work is an EvalTask (one genome × a list of scenarios) → EvalResult. It is a pure
// function of the task and the EvalContext (track, line, scenario set, rollout settings): every
// random draw comes from (run seed, stage, scenario index) through DeriveSeed, so the result
// does not depend on the thread, process or host that computes it. The DDS executor ships
// EvalTasks to workers encoded as synthesize.eval payloads (common/tasks/synthesize_task.h).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "common/planner/agent.h"
#include "common/planner/rollout.h"
#include "common/planner/spiral_lut.h"
#include "common/sim/vehicle.h"
#include "common/track/track.h"

namespace gtos::objective {

struct Scenario {
  AgentParams opponent;
  double ego_s = 0.0;      // m, arc length on the planner line
  double opp_offset = 0.0; // m, opponent's arc length minus the ego's (signed: + ahead)
  double ego_v = 0.0, opp_v = 0.0;  // m/s start speeds
  std::uint64_t sim_seed = 0;       // the world's seed (LiDAR noise)
};

// How the scenario set is drawn (the run config's synthesize section and the stage's stream).
struct ScenarioOptions {
  int count = 120;
  // The ego at a uniform random arc length of the planner line, the opponent on the line ahead
  // (probability 1/2) or behind at a uniform gap in [gap_min_m, gap_max_m]; both start on the
  // line at min(start_speed_mps, line speed there).
  double gap_min_m = 3.0, gap_max_m = 8.0;
  double start_speed_mps = 3.0;
  std::uint64_t stage_seed = 0;  // DeriveSeed(run seed, the synthesize stream)
};

// The run's scenario set: scenario j from Rng(DeriveSeed(stage_seed, j)).
std::vector<Scenario> MakeScenarios(const ScenarioOptions& options, const RaceLine& line);

struct EvalTask {
  std::uint64_t run_seed = 0;     // must equal the context's (guards a stale scenario set)
  int generation = 0;
  int genome = 0;                 // index within the generation
  AgentParams theta;              // the genome
  std::vector<int> scenarios;     // indices into the scenario set, evaluated in this order
};

// One rollout's raw outcome for the ego (car 0).
struct ScenarioOutcome {
  double f_agg = 0.0;   // m (before the bonus)
  double f_res = 0.0;   // s (before the bonus)
  bool crash = false;          // any collision of the ego (wall or car)
  bool crash_opponent = false; // a car–car collision of the ego
  bool overtake = false;       // the ego moved ahead of the opponent at least once
  bool operator==(const ScenarioOutcome&) const = default;
};

struct EvalResult {
  int generation = 0;
  int genome = 0;
  std::vector<ScenarioOutcome> outcomes;  // one per task scenario, in task order
  bool operator==(const EvalResult&) const = default;
};

struct BonusWeights {
  double overtake_agg = 0.1, crash_agg = 0.1, crash_res = 1.0;
};

// The exploration bonus applied to one rollout (docs/choices.md#population-synthesis): an overtake
// raises the rollout's
// aggressiveness by overtake_agg (10 %) of its magnitude, f_agg += 0.1 |f_agg|; a crash into
// the opponent raises it by crash_agg (10 %) and restraint by crash_res (1 s). Both events add up
// (each 10 % of the raw |f_agg|). "Raise" is taken literally: a negative f_agg moves towards 0.
std::array<double, 2> BonusedV(const ScenarioOutcome& o, const BonusWeights& w);

// A genome's summary: V = mean of the bonused (f_agg, f_res); rates = fraction of scenarios.
struct GenomeScore {
  std::array<double, 2> v{0.0, 0.0};
  double crash_rate = 0.0, overtake_rate = 0.0;
};
GenomeScore Score(const EvalResult& result, const BonusWeights& w);

// What every evaluator shares, read-only: the constant model and the scenario set.
struct EvalContext {
  std::uint64_t run_seed = 0;         // the scenario set's seed; tasks must carry the same
  const TrackModel* track = nullptr;
  const RaceLine* line = nullptr;
  const SpiralLut* lut = nullptr;
  VehicleParams vehicle;
  RolloutConfig rollout;              // duration = segment_s, tau_max = tau_max_s
  std::vector<Scenario> scenarios;
};

// One per thread: owns a Race (the mutable simulator and planner scratch).
class Evaluator {
 public:
  explicit Evaluator(const EvalContext& context);
  EvalResult Evaluate(const EvalTask& task);

 private:
  const EvalContext* ctx_;
  Race race_;
};

}  // namespace gtos::objective
