// Lattice planner and rollout throughput. Targets (issue 4): <= 1 ms per plan and <= 25 ms per
// 8-s head-to-head segment on one core.
//   build/bin/planner_bench --benchmark_format=json
#include <benchmark/benchmark.h>

#include "common/planner/frenet_planner.h"
#include "common/planner/race_setup.h"
#include "common/planner/rollout.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

struct Setup {
  TrackModel track = TrackModel::Load(testing::TrackDir("Spielberg"));
  VehicleParams vp;
  RaceLine line = PlannerLine(track, vp);
  const SpiralLut& lut = SharedSpiralLut();
  AgentParams agent = LoadAgentParams(std::filesystem::path(GTOS_DEPLOY_DIR) / "agents" / "default.yaml");
};
Setup& S() {
  static Setup s;
  return s;
}

void BM_SpiralNewtonCold(benchmark::State& state) {
  const Pose2 goal{2.2, 0.6, 0.25};
  for (auto _ : state) benchmark::DoNotOptimize(SolveSpiral(goal, SpiralInitialGuess(goal, 0.1)));
}
BENCHMARK(BM_SpiralNewtonCold);

void BM_SpiralLutLookup(benchmark::State& state) {
  const Pose2 goal{2.23, 0.61, 0.27};
  Spiral sp;
  for (auto _ : state) benchmark::DoNotOptimize(S().lut.Lookup(goal, 0.1, &sp));
}
BENCHMARK(BM_SpiralLutLookup);

void BM_SpiralLutSolve(benchmark::State& state) {
  const Pose2 goal{2.23, 0.61, 0.27};
  for (auto _ : state) benchmark::DoNotOptimize(S().lut.Solve(goal, 0.1));
}
BENCHMARK(BM_SpiralLutSolve);

// One plan: 33 spirals, 165 candidates, costs, map and opponent checks, closed-loop check.
void BM_Plan(benchmark::State& state) {
  Setup& s = S();
  const LatticePlanner planner(s.track, s.line, s.lut, s.vp);
  PlannerScratch sc;
  std::vector<VehicleState> poses;
  for (int i = 0; i < 64; ++i) {
    const CarStart c = Race::OnLine(s.line, i * s.line.line.length() / 64, 0.0, 5.0);
    VehicleState x{};
    x[kX] = c.x;
    x[kY] = c.y;
    x[kPsi] = c.yaw;
    x[kV] = c.v;
    poses.push_back(x);
  }
  int i = 0;
  for (auto _ : state) {
    PlannerMemory mem;
    const VehicleState& x = poses[i];
    const VehicleState& o = poses[(i + 1) % 64];
    benchmark::DoNotOptimize(planner.Plan(s.agent, x, OpponentObservation{true, o[kX], o[kY], o[kPsi]}, &mem, &sc));
    i = (i + 1) % 64;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Plan)->Unit(benchmark::kMicrosecond);

// One Frenet plan (common/planner/frenet_planner.h): 416 candidates' costs, the cost-ordered
// checks until one passes, its closed-loop check; the other car 6 m ahead on the line.
void BM_FrenetPlan(benchmark::State& state) {
  Setup& s = S();
  const FrenetPlanner planner(s.track, s.line, s.vp);
  FrenetScratch sc;
  std::vector<VehicleState> poses;
  for (int i = 0; i < 64; ++i) {
    const CarStart c = Race::OnLine(s.line, i * s.line.line.length() / 64, 0.0, 5.0);
    VehicleState x{};
    x[kX] = c.x;
    x[kY] = c.y;
    x[kPsi] = c.yaw;
    x[kV] = c.v;
    poses.push_back(x);
  }
  std::vector<OpponentObservation> others;
  for (int i = 0; i < 64; ++i) {
    const CarStart c = Race::OnLine(s.line, i * s.line.line.length() / 64 + 6.0, 0.0, 3.0);
    others.push_back(OpponentObservation{true, c.x, c.y, c.yaw});
  }
  int i = 0;
  for (auto _ : state) {
    FrenetMemory mem;
    benchmark::DoNotOptimize(planner.Plan(poses[i], others[i], &mem, &sc));
    i = (i + 1) % 64;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FrenetPlan)->Unit(benchmark::kMicrosecond);

// One 8-s head-to-head segment: two planners at 10 Hz, physics at 100 Hz, f_res LiDAR at 40 Hz.
void BM_Segment8s(benchmark::State& state) {
  Setup& s = S();
  Race race(s.track, s.line, s.lut, s.vp);
  const CarStart starts[2] = {Race::OnLine(s.line, 20.0, 0.0, 5.0), Race::OnLine(s.line, 26.0, 0.0, 5.0)};
  const RaceSnapshot s0 = race.Start(starts, 1);
  const AgentParams agents[2] = {s.agent, s.agent};
  RolloutConfig cfg;
  for (auto _ : state) benchmark::DoNotOptimize(race.Run(s0, agents, cfg).cars[0].f_agg);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Segment8s)->Unit(benchmark::kMillisecond);

// The same segment with car 1 driven by the Frenet planner (20 Hz) on the same line.
void BM_Segment8sFrenetOpponent(benchmark::State& state) {
  Setup& s = S();
  Race race(s.track, s.line, s.lut, s.vp);
  const FrenetPlanner frenet(s.track, s.line, s.vp);
  const CarStart starts[2] = {Race::OnLine(s.line, 20.0, 0.0, 5.0), Race::OnLine(s.line, 26.0, 0.0, 5.0)};
  const RaceSnapshot s0 = race.Start(starts, 1);
  const AgentParams agents[2] = {s.agent, s.agent};
  RolloutConfig cfg;
  cfg.frenet[1] = &frenet;
  for (auto _ : state) benchmark::DoNotOptimize(race.Run(s0, agents, cfg).cars[0].f_agg);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Segment8sFrenetOpponent)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace gtos

BENCHMARK_MAIN();
