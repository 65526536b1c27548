// Optimizer and set benchmarks (issue 5):
//  - ask/tell overhead of one CMA-ES / MO-CMA-ES generation for n = 8, λ = μ = 100 (the planner's
//    θ and the paper's generation size), with a trivial objective so only the optimizer is timed;
//  - one exact k-DPP sample of N = 20 from 500 points (decomposition built once), and the whole
//    disjoint-subsets call (kernel + eigendecomposition + 2 samples).
// Run: build/bin/opt_bench --benchmark_format=json
#include <benchmark/benchmark.h>

#include <vector>

#include "common/core/random.h"
#include "common/opt/bounds.h"
#include "common/opt/cmaes.h"
#include "common/opt/dpp.h"
#include "common/opt/mo_cmaes.h"

namespace gtos::opt {
namespace {

void BM_CmaesAskTellGeneration(benchmark::State& state) {
  const BoxTransform box = PlannerThetaBox();
  CmaesOptions o;
  o.lower = box.lower();
  o.upper = box.upper();
  o.x0 = {0.8, 5.5, 5.5, 5.5, 5.5, 5.5, 5.5, 5.5};
  o.lambda = 100;
  o.sigma0 = 0.3;
  o.tol_x = 0.0;
  Cmaes es(o);
  std::vector<double> x(8);
  for (auto _ : state) {
    const int g = es.generation();
    for (int i = 0; i < 100; ++i) {
      es.Candidate(i, x);
      double f = 0;
      for (double v : x) f += v;
      es.Tell(g, i, f);  // the 100th tell runs the update and samples the next generation
    }
    if (es.sigma() < 1e-8) {  // keep the distribution from collapsing over long runs
      state.PauseTiming();
      es = Cmaes(o);
      state.ResumeTiming();
    }
  }
  state.SetItemsProcessed(state.iterations() * 100);  // evaluations told
}
BENCHMARK(BM_CmaesAskTellGeneration)->Unit(benchmark::kMicrosecond);

void BM_MoCmaesAskTellGeneration(benchmark::State& state) {
  const BoxTransform box = PlannerThetaBox();
  MoCmaesOptions o;
  o.lower = box.lower();
  o.upper = box.upper();
  o.mu = 100;
  o.reference_point = {100.0, 100.0};
  MoCmaes es(o);
  std::vector<double> x(8);
  for (auto _ : state) {
    const int g = es.generation();
    for (int i = 0; i < 100; ++i) {
      es.Candidate(i, x);
      double a = 0, b = 0;
      for (int k = 1; k < 8; ++k) a += x[static_cast<std::size_t>(k)];
      b = (x[0] - 0.6) * 100.0 - 0.5 * a;
      es.Tell(g, i, {a - 7.0 * x[0], 20.0 - b});
    }
  }
  state.SetItemsProcessed(state.iterations() * 100);
}
BENCHMARK(BM_MoCmaesAskTellGeneration)->Unit(benchmark::kMicrosecond);

Eigen::MatrixXd Points500() {
  Rng rng(9);
  Eigen::MatrixXd p(500, 2);
  for (int i = 0; i < 500; ++i) p.row(i) << rng.Uniform(-10, 10), rng.Uniform(0, 5);
  return p;
}

void BM_KDppSample20Of500(benchmark::State& state) {
  const Eigen::MatrixXd p = Points500();
  const KDpp dpp(RbfKernel(p, MedianPairwiseDistance(p)), 20);
  Rng rng(1);
  for (auto _ : state) benchmark::DoNotOptimize(dpp.Sample(&rng));
}
BENCHMARK(BM_KDppSample20Of500)->Unit(benchmark::kMicrosecond);

void BM_KDppDecompose500(benchmark::State& state) {
  const Eigen::MatrixXd p = Points500();
  const Eigen::MatrixXd l = RbfKernel(p, MedianPairwiseDistance(p));
  for (auto _ : state) {
    const KDpp dpp(l, 20);
    benchmark::DoNotOptimize(dpp.eigenvalues().data());
  }
}
BENCHMARK(BM_KDppDecompose500)->Unit(benchmark::kMillisecond);

void BM_DisjointKDppSubsets2x20Of500(benchmark::State& state) {
  const Eigen::MatrixXd p = Points500();
  DppSubsetOptions o;
  Rng rng(2);
  for (auto _ : state) benchmark::DoNotOptimize(DisjointKDppSubsets(p, o, &rng));
}
BENCHMARK(BM_DisjointKDppSubsets2x20Of500)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace gtos::opt

BENCHMARK_MAIN();
