// CFR on one enumerated 4,096-game tree (m = 4, k = 2: 546 infosets, 5,461 nodes), the exact
// NashConv, building the game, and enumeration with the analytic synthetic simulator (the
// enumerator's own overhead; real segments cost a racing-simulator rollout each).
//   build/bin/game_bench --benchmark_format=json
#include <benchmark/benchmark.h>

#include "common/game/best_response.h"
#include "common/game/cfr.h"
#include "common/game/objective_game.h"
#include "common/game/synthetic_simulator.h"

namespace gtos::game {
namespace {

SyntheticSimulatorParams Params() {
  SyntheticSimulatorParams p;
  p.momentum = 0.3;
  p.noise = 0.2;
  p.seed = 5;
  return p;
}

const EnumeratedTree& Tree() {
  static const EnumeratedTree t = [] {
    SyntheticSegmentSimulator sim(Params());
    ObjectivePoint e0, o0;
    e0.v = {0.5, 1.0, 0, 0};
    o0.v = {-0.5, 1.5, 0, 0};
    return EnumerateTree(sim, sim.Start(), e0, o0, ObjectiveGameConfig{});
  }();
  return t;
}

const ObjectiveGame& Game() {
  static const ObjectiveGame g = BuildObjectiveGame(Tree());
  return g;
}

// One CFR iteration (both players) on the tree; state carried across iterations, as in a run.
void BM_CfrIteration(benchmark::State& state) {
  const CfrOptions o = state.range(0) == 0 ? CfrOptions::Vanilla() : CfrOptions::Plus();
  CfrSolver s(Game().game, o);
  for (auto _ : state) {
    s.Iterate(1);
    benchmark::DoNotOptimize(s.current_policy().data());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(state.range(0) == 0 ? "cfr" : "cfr+");
}
BENCHMARK(BM_CfrIteration)->Arg(0)->Arg(1);

// A whole tree: a fresh solver, a fixed number of iterations and the exact NashConv at the end.
void BM_CfrTree(benchmark::State& state) {
  const int iters = static_cast<int>(state.range(1));
  const CfrOptions o = state.range(0) == 0 ? CfrOptions::Vanilla() : CfrOptions::Plus();
  double nash_conv = 0.0;
  for (auto _ : state) {
    CfrSolver s(Game().game, o);
    s.Iterate(iters);
    nash_conv = NashConv(Game().game, s.AveragePolicy()).nash_conv;
    benchmark::DoNotOptimize(nash_conv);
  }
  state.counters["nash_conv_m"] = nash_conv;
  state.SetLabel(state.range(0) == 0 ? "cfr" : "cfr+");
}
BENCHMARK(BM_CfrTree)->Args({0, 1000})->Args({1, 1000})->Args({1, 200})->Unit(benchmark::kMillisecond);

// The pipeline's per-tree call: CFR+ to NashConv <= 1e-3 m (checked every 50 iterations).
void BM_SolveTreeToConvergence(benchmark::State& state) {
  SolveOptions o;
  o.cfr = CfrOptions::Plus();
  o.target_nash_conv = 1e-3;
  o.check_every = 50;
  TreeSolution sol;
  for (auto _ : state) {
    sol = SolveObjectiveGame(Game(), o);
    benchmark::DoNotOptimize(sol.target.data());
  }
  state.counters["iterations"] = sol.solve.iterations;
  state.counters["nash_conv_m"] = sol.solve.nash.nash_conv;
}
BENCHMARK(BM_SolveTreeToConvergence)->Unit(benchmark::kMillisecond);

void BM_NashConv(benchmark::State& state) {
  const auto u = UniformPolicy(Game().game);
  for (auto _ : state) benchmark::DoNotOptimize(NashConv(Game().game, u).nash_conv);
}
BENCHMARK(BM_NashConv)->Unit(benchmark::kMicrosecond);

void BM_BuildGame(benchmark::State& state) {
  for (auto _ : state) {
    ObjectiveGame g = BuildObjectiveGame(Tree());
    benchmark::DoNotOptimize(g.game.num_nodes());
  }
}
BENCHMARK(BM_BuildGame)->Unit(benchmark::kMicrosecond);

// Enumeration overhead per tree with the analytic simulator: prefix-shared (4,369 segments)
// vs naive replay (16,384).
void BM_Enumerate(benchmark::State& state) {
  const bool naive = state.range(0) == 1;
  ObjectivePoint e0, o0;
  e0.v = {0.5, 1.0, 0, 0};
  std::int64_t segments = 0;
  for (auto _ : state) {
    SyntheticSegmentSimulator sim(Params());
    const EnumeratedTree t = naive ? EnumerateTreeNaive(sim, sim.Start(), e0, o0, ObjectiveGameConfig{})
                                   : EnumerateTree(sim, sim.Start(), e0, o0, ObjectiveGameConfig{});
    segments = t.segments_simulated;
    benchmark::DoNotOptimize(t.progress_ego.data());
  }
  state.counters["segments"] = static_cast<double>(segments);
  state.SetLabel(naive ? "naive" : "prefix-shared");
}
BENCHMARK(BM_Enumerate)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace gtos::game

BENCHMARK_MAIN();
