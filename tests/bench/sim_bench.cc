// Simulator throughput: one car's dynamics step, one 1080-beam scan at race-line poses, and a
// full 2-car world step with both scans. f1tenth_gym on this kind of machine
// (docs/references.md#f1tenth_gym): 2-car step with scans 1,863-2,065/s, one scan 7,620-7,784/s.
//   build/bin/sim_bench --benchmark_format=json
#include <benchmark/benchmark.h>

#include "common/control/pure_pursuit.h"
#include "common/sim/lidar.h"
#include "common/sim/vehicle.h"
#include "common/sim/world.h"
#include "common/track/track.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

const TrackModel& Spielberg() {
  static const TrackModel t = TrackModel::Load(testing::TrackDir("Spielberg"));
  return t;
}

void BM_DynamicsStep(benchmark::State& state) {
  const VehicleParams p;
  VehicleState x{};
  x[kV] = 5.0;
  const VehicleInput u{0.5, 1.0};
  for (auto _ : state) {
    StepRk4(&x, u, 0.01, p);
    if (x[kV] > 15.0) x[kV] = 5.0;
    benchmark::DoNotOptimize(x);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DynamicsStep);

void BM_Scan(benchmark::State& state) {
  const TrackModel& t = Spielberg();
  const Lidar lidar;
  const RaceLine& rl = t.raceline();
  std::vector<float> r(1080);
  std::uint64_t seed = 1;
  int i = 0;
  for (auto _ : state) {
    lidar.ScanMap(t.map(), rl.line.x()[i], rl.line.y()[i], rl.psi[i], r);
    lidar.AddNoise(seed++, r);
    benchmark::DoNotOptimize(r.data());
    i = (i + 7) % rl.line.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Scan);

// The portable kernel alone (what ScanMap runs without AVX-512), no noise.
void BM_ScanPortableKernel(benchmark::State& state) {
  const TrackModel& t = Spielberg();
  const Lidar lidar;
  const RaceLine& rl = t.raceline();
  std::vector<float> r(1080);
  int i = 0;
  for (auto _ : state) {
    lidar.ScanMapPortable(t.map(), rl.line.x()[i], rl.line.y()[i], rl.psi[i], 0, lidar.beams(), r);
    benchmark::DoNotOptimize(r.data());
    i = (i + 7) % rl.line.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ScanPortableKernel);

// The kernel ScanMap runs (AVX-512 where compiled in), no noise.
void BM_ScanKernel(benchmark::State& state) {
  const TrackModel& t = Spielberg();
  const Lidar lidar;
  const RaceLine& rl = t.raceline();
  std::vector<float> r(1080);
  int i = 0;
  for (auto _ : state) {
    lidar.ScanMap(t.map(), rl.line.x()[i], rl.line.y()[i], rl.psi[i], r);
    benchmark::DoNotOptimize(r.data());
    i = (i + 7) % rl.line.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ScanKernel);

void BM_ScanNaive(benchmark::State& state) {
  const TrackModel& t = Spielberg();
  const Lidar lidar;
  const RaceLine& rl = t.raceline();
  std::vector<float> r(1080);
  int i = 0;
  for (auto _ : state) {
    lidar.ScanMapNaive(t.map(), rl.line.x()[i], rl.line.y()[i], rl.psi[i], r, 0.25);
    benchmark::DoNotOptimize(r.data());
    i = (i + 7) % rl.line.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ScanNaive);

// Two cars on the race line 3 m apart, pure pursuit, world step + both scans. The state is
// restored every 2000 steps so the cars stay on the track (MuJoCo's benchmark pattern).
void BM_WorldStepTwoCarsWithScans(benchmark::State& state) {
  const TrackModel& t = Spielberg();
  World world(t, VehicleParams{});
  CarStart starts[2];
  t.PoseAt(10.0, &starts[0].x, &starts[0].y, &starts[0].yaw);
  t.PoseAt(13.0, &starts[1].x, &starts[1].y, &starts[1].yaw);
  starts[0].v = starts[1].v = 4.0;
  world.Reset(starts, 1);
  const WorldState start = world.Snapshot();
  const PurePursuit pp(t.raceline(), PurePursuitConfig{0.6, 0.1, 2.0, 0.6});
  PurePursuitMemory mem[2];
  CarCommand cmd[2];
  // Controls are computed outside the timed region's inner work only once per step, as a
  // planner would; they are cheap next to the scans.
  std::int64_t k = 0;
  for (auto _ : state) {
    for (int c = 0; c < 2; ++c) cmd[c] = pp.Act(world.state().cars[c].x, &mem[c]);
    world.Step(cmd);
    benchmark::DoNotOptimize(world.Scan(0).data());
    benchmark::DoNotOptimize(world.Scan(1).data());
    if (++k % 2000 == 0) {
      world.Restore(start);
      mem[0] = mem[1] = PurePursuitMemory{};
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_WorldStepTwoCarsWithScans);

void BM_WorldStepTwoCarsNoScans(benchmark::State& state) {
  const TrackModel& t = Spielberg();
  World world(t, VehicleParams{});
  CarStart starts[2];
  t.PoseAt(10.0, &starts[0].x, &starts[0].y, &starts[0].yaw);
  t.PoseAt(13.0, &starts[1].x, &starts[1].y, &starts[1].yaw);
  starts[0].v = starts[1].v = 4.0;
  world.Reset(starts, 1);
  const WorldState start = world.Snapshot();
  const PurePursuit pp(t.raceline(), PurePursuitConfig{0.6, 0.1, 2.0, 0.6});
  PurePursuitMemory mem[2];
  CarCommand cmd[2];
  std::int64_t k = 0;
  for (auto _ : state) {
    for (int c = 0; c < 2; ++c) cmd[c] = pp.Act(world.state().cars[c].x, &mem[c]);
    world.Step(cmd);
    if (++k % 2000 == 0) {
      world.Restore(start);
      mem[0] = mem[1] = PurePursuitMemory{};
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_WorldStepTwoCarsNoScans);

}  // namespace
}  // namespace gtos

BENCHMARK_MAIN();
