// The regret MLP (issue 7) at the paper's shape, 40 → 2048 → 1, batch 1024:
//  - BM_TrainStep/threads/chunk: one training step (forward, L1 loss, backward, slice
//    reduction, Adam) on a batch of 1024 — samples/s and the GFLOP/s of the step, next to
//    Eigen's single-precision GEMM throughput measured in the same benchmark, on the same
//    threads, on the step's own GEMM shapes (pct_of_gemm = train GFLOP/s ÷ GEMM GFLOP/s;
//    pct_of_1024cube: the same against a square 1024³ product, Eigen's best case);
//  - BM_Gemm/shape/threads: those GEMMs alone (forward 2048x40 · 40xN, weight gradient
//    2048xN · Nx40, N = 1024 on one thread, 512 per thread on two);
//  - BM_Infer4: one infoset's actions (4 rows) through Predictor — the online agent's path.
//   build/bin/nn_bench --benchmark_format=json
// FLOPs of a training sample: 2·(40·2048 + 2048) forward, 2·(40·2048 + 2048) for the weight
// gradients and 2·2048 for the hidden layer's back-propagated gradient (no input gradient):
// 339,968 (elementwise work not counted).
#include <benchmark/benchmark.h>

#include <chrono>

#include "common/core/random.h"
#include "common/nn/model_file.h"
#include "common/nn/slice_workers.h"
#include "common/nn/train.h"

namespace gtos::nn {
namespace {

constexpr int kIn = 40, kHidden = 2048, kBatch = 1024;
constexpr double kTrainFlopsPerSample = 4.0 * kIn * kHidden + 6.0 * kHidden;

struct GemmOperands {
  Matrix<float> w, x, c, d, gw;
  explicit GemmOperands(int n)
      : w(Matrix<float>::Random(kHidden, kIn)),
        x(Matrix<float>::Random(kIn, n)),
        c(kHidden, n),
        d(Matrix<float>::Random(kHidden, n)),
        gw(kHidden, kIn) {}
  void Forward() { c.noalias() = w * x; }                 // 2·2048·40·n flops
  void WeightGrad() { gw.noalias() = d * x.transpose(); }  // 2·2048·n·40 flops
};

// GEMM GFLOP/s of a shape on `threads` threads, each on its own operands with n = 1024/threads
// columns (what a training slice multiplies), timed for about `seconds`.
double GemmGflops(bool forward, int threads, double seconds) {
  const int n = kBatch / threads;
  std::vector<GemmOperands> ops;
  for (int t = 0; t < threads; ++t) ops.emplace_back(n);
  SliceWorkers workers(threads);
  auto body = [&](int s) { forward ? ops[static_cast<std::size_t>(s)].Forward() : ops[static_cast<std::size_t>(s)].WeightGrad(); };
  workers.Run(threads, body);  // warm-up
  long reps = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double el = 0;
  do {
    for (int k = 0; k < 10; ++k) workers.Run(threads, body);
    reps += 10;
    el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } while (el < seconds);
  return 2.0 * kHidden * kIn * kBatch * static_cast<double>(reps) / el * 1e-9;
}

// Eigen's best case for reference: a square 1024³ product per thread.
double SquareGemmGflops(int threads, double seconds) {
  constexpr int kN = 1024;
  std::vector<Matrix<float>> a, b, c;
  for (int t = 0; t < threads; ++t) {
    a.push_back(Matrix<float>::Random(kN, kN));
    b.push_back(Matrix<float>::Random(kN, kN));
    c.emplace_back(kN, kN);
  }
  SliceWorkers workers(threads);
  auto body = [&](int s) {
    const auto i = static_cast<std::size_t>(s);
    c[i].noalias() = a[i] * b[i];
  };
  workers.Run(threads, body);
  long reps = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double el = 0;
  do {
    workers.Run(threads, body);
    ++reps;
    el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } while (el < seconds);
  return 2.0 * kN * kN * kN * threads * static_cast<double>(reps) / el * 1e-9;
}

void BM_Gemm(benchmark::State& state) {
  const bool forward = state.range(0) == 0;
  const int threads = static_cast<int>(state.range(1));
  const int n = kBatch / threads;
  std::vector<GemmOperands> ops;
  for (int t = 0; t < threads; ++t) ops.emplace_back(n);
  SliceWorkers workers(threads);
  auto body = [&](int s) { forward ? ops[static_cast<std::size_t>(s)].Forward() : ops[static_cast<std::size_t>(s)].WeightGrad(); };
  for (auto _ : state) {
    workers.Run(threads, body);
    benchmark::DoNotOptimize(ops[0].c.data());
    benchmark::DoNotOptimize(ops[0].gw.data());
  }
  state.counters["GFLOPs"] = benchmark::Counter(2.0 * kHidden * kIn * kBatch * static_cast<double>(state.iterations()) * 1e-9,
                                                benchmark::Counter::kIsRate);
  state.SetLabel(forward ? "2048x40 * 40x1024 (forward)" : "2048x1024 * 1024x40 (weight gradient)");
}
BENCHMARK(BM_Gemm)->Args({0, 1})->Args({1, 1})->Args({0, 2})->Args({1, 2})->UseRealTime();

void BM_TrainStep(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  TrainOptions o;  // paper: L1, Adam lr 0.005, batch 1024; 2 slices
  o.threads = threads;
  o.chunk = static_cast<int>(state.range(1));
  Trainer t(MlpSpec{{kIn, kHidden, 1}, Activation::kLeakyRelu}, o);
  t.InitParams();
  Samples data;
  data.x = Matrix<float>::Random(kIn, 4 * kBatch);
  data.y = Matrix<float>::Random(1, 4 * kBatch);
  std::vector<int> idx(kBatch);
  Rng rng(1);
  for (int& i : idx) i = static_cast<int>(rng.UniformInt(4 * kBatch));
  t.Step(data, idx, o.lr);  // warm-up
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    benchmark::DoNotOptimize(t.Step(data, idx, o.lr));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double iters = static_cast<double>(state.iterations());
  const double train = iters * kBatch * kTrainFlopsPerSample / wall * 1e-9;
  // The reference, measured now on the same threads: the step's two big products have equal
  // flops, so their combined rate is the harmonic mean.
  const double fwd = GemmGflops(true, threads, 0.3), grad = GemmGflops(false, threads, 0.3);
  const double gemm = 2.0 / (1.0 / fwd + 1.0 / grad);
  state.counters["samples_per_s"] = iters * kBatch / wall;
  state.counters["train_GFLOPs"] = train;
  state.counters["gemm_GFLOPs"] = gemm;
  state.counters["gemm_fwd_GFLOPs"] = fwd;
  state.counters["gemm_wgrad_GFLOPs"] = grad;
  state.counters["pct_of_gemm"] = 100.0 * train / gemm;
  const double square = SquareGemmGflops(threads, 0.3);
  state.counters["gemm_1024cube_GFLOPs"] = square;
  state.counters["pct_of_1024cube"] = 100.0 * train / square;
  state.SetLabel("threads " + std::to_string(threads) + ", chunk " + std::to_string(o.chunk));
}
BENCHMARK(BM_TrainStep)
    ->ArgNames({"threads", "chunk"})
    ->Args({1, 64})
    ->Args({2, 64})
    ->Args({1, 32})
    ->Args({1, 128})
    ->Args({1, 256})
    ->Args({1, 512})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The online agent's query: one infoset's 4 actions, standardized and through the network.
void BM_Infer4(benchmark::State& state) {
  const MlpSpec spec{{kIn, kHidden, 1}, Activation::kLeakyRelu};
  const ParamLayout layout(spec);
  MlpModel m{spec, Standardizer::Identity(kIn), Eigen::VectorXf::Zero(layout.size()), Eigen::VectorXf(),
             std::string(64, 'a'), std::string(64, 'b')};
  Rng rng(2);
  InitPytorchDefault<float>(spec, layout, &rng, std::span<float>(m.params.data(), m.params.size()));
  Predictor p(m, 4);
  const Matrix<float> rows = Matrix<float>::Random(kIn, 4);  // 4 rows of 40, row-major = this column-major block
  float out[4];
  for (auto _ : state) {
    p.Predict(rows.data(), 4, out);
    benchmark::DoNotOptimize(out);
  }
  state.SetLabel("4 rows, 40 -> 2048 -> 1");
}
BENCHMARK(BM_Infer4)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace gtos::nn

BENCHMARK_MAIN();
