#include "common/stages/enumerate.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/config/section.h"
#include "common/config/stage.h"
#include "common/stages/synthesize.h"

namespace gtos::stages {
namespace {

template <class V>
void VisitEnumerate(EnumerateSection& s, V& v) {
  v.Int("segments", &s.segments, 2, 6);
  v.Double("step", &s.step, 1e-6, 1000.0);
  v.Double("horizon_s", &s.horizon_s, 0.1, 3600.0);
  v.Double("lidar_hz", &s.lidar_hz, 1.0, 100.0);  // a racer bundle carries it: [1, 100] Hz there too
  v.Double("gap_m", &s.gap_m, 1.0, 50.0);
  v.Double("start_speed_mps", &s.start_speed_mps, 0.0, 20.0);
  v.String("start", &s.start);
  v.Double("start_s_m", &s.start_s_m, 0.0, 1e6);
  v.Int("cfr_plus", &s.cfr_plus, 0, 1);
  v.Int("max_iterations", &s.max_iterations, 1, 10000000);
  v.Double("target_nash_conv", &s.target_nash_conv, 0.0, 1000.0);
  v.Int("max_pairs", &s.max_pairs, 0, 1000000);
  v.String("features", &s.features);
}

// The trees: P_DPP1 x P_DPP2 pairs, or the first max_pairs.
double Trees(const config::RunConfig& c) {
  const SynthesizeSection& s = c.Get<SynthesizeSection>();
  const EnumerateSection& e = c.Get<EnumerateSection>();
  const double pairs = static_cast<double>(s.dpp_size) * s.dpp_size;
  return e.max_pairs > 0 ? std::min<double>(e.max_pairs, pairs) : pairs;
}

}  // namespace

double DatasetBytes(const config::RunConfig& c) {
  const EnumerateSection& e = c.Get<EnumerateSection>();
  const double games = std::pow(16.0, e.segments - 1);
  const double rows = Trees(c) * 8.0 * (games - 1.0) / 15.0;  // 8 x sum_{d < m-1} 16^d per tree
  return rows * 300.0;
}

}  // namespace gtos::stages

GTOS_STAGE(enumerate) {
  using stages::EnumerateSection;
  Stage stage;
  stage.name = "enumerate";
  stage.summary = "every game of every P_DPP1 x P_DPP2 pair, CFR, the regret dataset";
  stage.section = Visited<EnumerateSection>(stage.name, [](auto& s, auto& v) { stages::VisitEnumerate(s, v); });
  stage.check = [](const RunConfig& c, const std::string& where) {
    const EnumerateSection& e = c.Get<EnumerateSection>();
    OneOf(where, "enumerate.features", e.features, {"paper", "race_gap"});
    if (e.start != "random" && e.start != "fixed") {
      throw Error(where + ": enumerate.start = \"" + e.start + "\": expected \"random\" or \"fixed\"");
    }
  };
  // trees x 16^(m-1) x 64 B (every game of every tree, held until merged) + the dataset.
  stage.memory = [](const RunConfig& c) {
    const EnumerateSection& e = c.Get<EnumerateSection>();
    const double games = std::pow(16.0, e.segments - 1);
    return MemoryNeed{stages::Trees(c) * games * 64.0 + stages::DatasetBytes(c),
                      "synthesize.dpp_size (now " + std::to_string(c.Get<stages::SynthesizeSection>().dpp_size) +
                          ", trees = its square), enumerate.max_pairs or enumerate.segments (now " +
                          std::to_string(e.segments) + ")"};
  };
  stage.seed_stream = stages::kEnumerateSeedStream;
  stage.kinds = {{stages::kEnumerateKind, "worker"}};
  // The game's shape and features, for `gtos report --compare` (from the run's config).
  stage.report.collect = [](const std::filesystem::path&, const RunConfig* c, nlohmann::json& r) {
    if (c == nullptr) return;
    const EnumerateSection& e = c->Get<EnumerateSection>();
    r["features"] = e.features;
    r["game"] = {{"segments", e.segments}, {"horizon_s", e.horizon_s}, {"step", e.step}};
  };
  return stage;
}
