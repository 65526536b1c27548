#include "common/stages/synthesize.h"

#include <string>

#include "common/config/section.h"
#include "common/config/stage.h"

namespace gtos::stages {
namespace {

template <class V>
void VisitSynthesize(SynthesizeSection& s, V& v) {
  v.Int("generations", &s.generations, 1, 100000);
  v.Int("population", &s.population, 2, 100000);
  v.Int("scenarios", &s.scenarios, 1, 100000);
  v.Double("segment_s", &s.segment_s, 0.1, 600.0);
  v.Double("gap_min_m", &s.gap_min_m, 1.0, 50.0);
  v.Double("gap_max_m", &s.gap_max_m, 1.0, 50.0);
  v.Double("start_speed_mps", &s.start_speed_mps, 0.0, 20.0);
  v.Double("tau_max_s", &s.tau_max_s, 0.1, 100.0);
  v.Double("overtake_agg_bonus", &s.overtake_agg_bonus, 0.0, 10.0);
  v.Double("crash_agg_bonus", &s.crash_agg_bonus, 0.0, 10.0);
  v.Double("crash_res_bonus", &s.crash_res_bonus, 0.0, 100.0);
  v.Double("sigma0", &s.sigma0, 1e-6, 1.0);
  v.Double("ref_agg_m", &s.ref_agg_m, -1000.0, 1000.0);
  v.Double("ref_res_s", &s.ref_res_s, -1000.0, 1000.0);
  v.Double("d_near", &s.d_near, 0.0, 1000.0);
  v.Int("dpp_size", &s.dpp_size, 1, 10000);
  v.Int("eval_dpp_size", &s.eval_dpp_size, 0, 10000);
}

}  // namespace
}  // namespace gtos::stages

GTOS_STAGE(synthesize) {
  using stages::SynthesizeSection;
  Stage stage;
  stage.name = "synthesize";
  stage.summary = "MO-CMA-ES over planner policies; population.csv, P_pf, P_no, DPP subsets";
  stage.section = Visited<SynthesizeSection>(stage.name, [](auto& s, auto& v) { stages::VisitSynthesize(s, v); });
  stage.check = [](const RunConfig& c, const std::string& where) {
    const SynthesizeSection& s = c.Get<SynthesizeSection>();
    if (s.gap_min_m > s.gap_max_m) {
      throw Error(where + ": synthesize.gap_min_m = " + Num(s.gap_min_m) + " exceeds synthesize.gap_max_m = " +
                  Num(s.gap_max_m));
    }
  };
  // population x scenarios x 256 B (the tasks, results and payloads of a generation)
  // + generations x population x 2 KiB (P_all and its state.json)
  // + 16 B x (generations x population)^2 (the DPP kernel over P_no <= P_all).
  // Doubles: the products of in-range values would overflow 64-bit integers (1e5^4).
  stage.memory = [](const RunConfig& c) {
    const SynthesizeSection& s = c.Get<SynthesizeSection>();
    const double p_all = static_cast<double>(s.generations) * s.population;
    return MemoryNeed{256.0 * s.population * s.scenarios + 2048.0 * p_all + 16.0 * p_all * p_all,
                      "synthesize.population x synthesize.scenarios (now " + std::to_string(s.population) + " x " +
                          std::to_string(s.scenarios) + ") or synthesize.generations x synthesize.population (now " +
                          std::to_string(s.generations) + " x " + std::to_string(s.population) + ")"};
  };
  stage.seed_stream = stages::kSynthesizeSeedStream;
  stage.kinds = {{stages::kSynthesizeKind, "worker"}};
  return stage;
}
