// Cost of one enumerated game tree on the real racing simulator (prefix sharing), one core.
// m = 4, k = 2 (the paper's tree: 4,369 segments of 8 s) takes minutes: run it on purpose,
//   build/bin/enumerate_bench --benchmark_filter=M4
// m = 3 (273 segments) gives the per-segment cost quickly.
#include <benchmark/benchmark.h>

#include "common/planner/race_setup.h"
#include "common/objective/segment_simulator.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

void RunTree(benchmark::State& state, int m) {
  const TrackModel track = TrackModel::Load(testing::TrackDir("Spielberg"));
  const VehicleParams vp;
  const RaceLine line = PlannerLine(track, vp);
  Race race(track, line, SharedSpiralLut(), vp);
  objective::Population pop;
  for (int i = 0; i < 9; ++i) {
    opt::GenomeRecord r;
    r.index = i;
    r.theta = {0.6 + 0.05 * i, 5, 5, 5, 5, 10.0 - i, 1.0 + i, 3};
    r.v = {-4.0 + i, 0.3 - 0.01 * i};
    pop.archive.Add(r);
    pop.near_optimal.push_back(i);
  }
  objective::SpaceSpec raw;
  raw.units = objective::Units::kRaw;
  const objective::ObjectiveSpace space(&pop, raw);
  const CarStart s[2] = {Race::OnLine(line, 30.0, 0.0, 3.0), Race::OnLine(line, 35.0, 0.0, 3.0)};
  const RaceSnapshot start = race.Start(s, 1);
  objective::RaceSegmentSimulator sim(&race, &space, RolloutConfig{});
  game::ObjectiveGameConfig g;
  g.num_segments = m;
  g.horizon_s = 8.0 * m;
  game::ObjectivePoint ego, opp;
  ego.v = {0.0, 0.26, 0, 0};
  opp.v = {0.0, 0.26, 0, 0};
  std::int64_t segments = 0;
  for (auto _ : state) {
    const game::EnumeratedTree t = game::EnumerateTree(sim, start, ego, opp, g);
    segments += t.segments_simulated;
  }
  state.SetItemsProcessed(segments);  // items: 8-s segments simulated
  state.counters["segments_per_tree"] = static_cast<double>(segments) / static_cast<double>(state.iterations());
  state.counters["segments_per_s"] = benchmark::Counter(static_cast<double>(segments), benchmark::Counter::kIsRate);
}

void BM_TreeM3K2(benchmark::State& state) { RunTree(state, 3); }
void BM_TreeM4K2(benchmark::State& state) { RunTree(state, 4); }
BENCHMARK(BM_TreeM3K2)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_TreeM4K2)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace gtos

BENCHMARK_MAIN();
