// Race-line optimisation time per shipped track (`gtos raceline` without the I/O): the whole IQP
// with default options (issue #3 asks for <= 2 s per track). Reports the IQP steps and the
// interior-point iterations of all its QPs as counters.
//   build/bin/raceline_bench --benchmark_format=json
#include <benchmark/benchmark.h>

#include "common/raceline/min_curvature.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

void BM_OptimizeMinCurvature(benchmark::State& state, const char* name) {
  const TrackModel track = TrackModel::Load(testing::TrackDir(name));
  const VehicleParams p;
  int steps = 0, qp_iterations = 0;
  for (auto _ : state) {
    const MinCurvatureResult r = OptimizeMinCurvature(track, p, MinCurvatureOptions{}, {8.0, 1.0});
    steps = static_cast<int>(r.iterations.size());
    qp_iterations = 0;
    for (const MinCurvatureIteration& it : r.iterations) qp_iterations += it.qp_iterations;
    benchmark::DoNotOptimize(r.line.line.length());
  }
  state.counters["iqp_steps"] = steps;
  state.counters["qp_iterations"] = qp_iterations;
}
BENCHMARK_CAPTURE(BM_OptimizeMinCurvature, Spielberg, "Spielberg")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OptimizeMinCurvature, MoscowRaceway, "MoscowRaceway")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OptimizeMinCurvature, Oschersleben, "Oschersleben")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OptimizeMinCurvature, Monza, "Monza")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace gtos

BENCHMARK_MAIN();
