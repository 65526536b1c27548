// Lattice planner and rollout throughput, items/s each. Targets (issue 14, on a day on which
// f1tenth_gym's Simulator.step does 2,065 steps/s): <= 40 us per plan and <= 12 ms per 8-s
// head-to-head segment on one core.
//   build/bin/planner_bench --benchmark_format=json
#include <benchmark/benchmark.h>

#include "common/planner/frenet_planner.h"
#include "common/planner/race_setup.h"
#include "common/planner/rollout.h"
#include "common/sim/collision.h"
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

// n poses on the line (d m to its left, speed v) every `spacing` m, or spread evenly over the lap
// when spacing is 0.
std::vector<VehicleState> LinePoses(const RaceLine& line, int n, double d, double v, double spacing = 0.0) {
  std::vector<VehicleState> poses;
  for (int i = 0; i < n; ++i) {
    const CarStart c = Race::OnLine(line, spacing > 0.0 ? i * spacing : i * line.line.length() / n, d, v);
    VehicleState x{};
    x[kX] = c.x;
    x[kY] = c.y;
    x[kPsi] = c.yaw;
    x[kV] = c.v;
    poses.push_back(x);
  }
  return poses;
}

// One plan: 33 spirals, 165 candidates, costs, map and opponent checks, closed-loop check.
// BM_Plan: at poses 0.8 m apart around the lap (a car at 8 m/s planning at 10 Hz: the map near
// the car is in cache, as in a race), the opponent 5.6 m ahead. BM_PlanSpreadPoses: at 64 poses
// spread over the lap, the opponent at the next one (every plan starts with a cold cache).
void PlanAt(benchmark::State& state, const std::vector<VehicleState>& poses, int opp_ahead) {
  Setup& s = S();
  const LatticePlanner planner(s.track, s.line, s.lut, s.vp);
  PlannerScratch sc;
  const std::size_t n = poses.size();
  std::size_t i = 0;
  for (auto _ : state) {
    PlannerMemory mem;
    const VehicleState& x = poses[i];
    const VehicleState& o = poses[(i + opp_ahead) % n];
    benchmark::DoNotOptimize(planner.Plan(s.agent, x, OpponentObservation{true, o[kX], o[kY], o[kPsi]}, &mem, &sc));
    i = (i + 1) % n;
  }
  state.SetItemsProcessed(state.iterations());
}
void BM_Plan(benchmark::State& state) {
  const RaceLine& line = S().line;
  const int n = static_cast<int>(line.line.length() / 0.8);
  PlanAt(state, LinePoses(line, n, 0.0, 5.0, 0.8), 7);
}
BENCHMARK(BM_Plan)->Unit(benchmark::kMicrosecond);
void BM_PlanSpreadPoses(benchmark::State& state) { PlanAt(state, LinePoses(S().line, 64, 0.0, 5.0), 1); }
BENCHMARK(BM_PlanSpreadPoses)->Unit(benchmark::kMicrosecond);

// The footprint check of one whole plan, as Plan makes it: every sampled candidate path (up to 33
// x 19 poses) against the walls, and the candidates that pass with the footprint grown by the
// wall margin beyond the first third. The paths are those of plans at poses 0.8 m apart around
// Spielberg, 0.5 m left of the line (so that more candidates reach the walls).
void BM_PlanFootprint(benchmark::State& state) {
  Setup& s = S();
  const LatticePlanner planner(s.track, s.line, s.lut, s.vp);
  const PlannerConfig& cfg = planner.config();
  constexpr int N = PlannerConfig::kSamples;
  const std::vector<VehicleState> poses =
      LinePoses(s.line, static_cast<int>(s.line.line.length() / 0.8), 0.5, 5.0, 0.8);
  std::vector<PlannerScratch> plans(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    PlannerMemory mem;
    planner.Plan(s.agent, poses[i], OpponentObservation{}, &mem, &plans[i]);
  }
  const OccupancyMap& map = s.track.map();
  std::size_t i = 0;
  std::int64_t hits = 0;
  for (auto _ : state) {
    const PlannerScratch& sc = plans[i];
    for (int k = 0; k < PlannerConfig::kSpatial; ++k) {
      if (!sc.sampled[k]) continue;
      const double *x = sc.x[k].data(), *y = sc.y[k].data(), *th = sc.th[k].data();
      const bool hit = PathHitsMap(map, x, y, th, 1, N, s.vp.length, s.vp.width);
      const bool close = !hit && PathHitsMap(map, x, y, th, (N + 2) / 3, N, s.vp.length + 2.0 * cfg.map_margin,
                                             s.vp.width + 2.0 * cfg.map_margin);
      hits += hit + close;
    }
    i = (i + 1) % plans.size();
  }
  benchmark::DoNotOptimize(hits);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PlanFootprint)->Unit(benchmark::kMicrosecond);

// One f_res LiDAR step of one car: its scan (map, the other car, noise) and the smallest time to
// collision over the beams, at the states of a recorded 8-s head-to-head segment.
void BM_FResLidarStep(benchmark::State& state) {
  Setup& s = S();
  Race race(s.track, s.line, s.lut, s.vp);
  const CarStart starts[2] = {Race::OnLine(s.line, 20.0, 0.0, 5.0), Race::OnLine(s.line, 26.0, 0.0, 5.0)};
  const RaceSnapshot s0 = race.Start(starts, 1);
  const AgentParams agents[2] = {s.agent, s.agent};
  std::vector<WorldState> states;
  RolloutConfig cfg;
  race.Run(s0, agents, cfg, [&](const World& w, const RaceSnapshot&, const PlannerScratch&) {
    if (w.state().step % 4 == 0) states.push_back(w.state());
  });
  World world(s.track, s.vp);
  std::size_t i = 0;
  double sum = 0.0;
  for (auto _ : state) {
    world.Restore(states[i]);
    sum += LidarTimeToCollision(&world, 0, cfg.tau_max) + LidarTimeToCollision(&world, 1, cfg.tau_max);
    i = (i + 1) % states.size();
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(2 * state.iterations());
}
BENCHMARK(BM_FResLidarStep)->Unit(benchmark::kMicrosecond);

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
