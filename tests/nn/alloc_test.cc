// Training steps, validation and prediction allocate nothing once the Trainer and Predictor
// exist: malloc/calloc/realloc (what Eigen uses) and the global operator new are counted.
// Replacing malloc is glibc's documented "replacing malloc" route: forward to __libc_*.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "common/core/random.h"
#include "common/nn/model_file.h"
#include "common/nn/train.h"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
void Count() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t n) noexcept {
  Count();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t m) noexcept {
  Count();
  return __libc_calloc(n, m);
}
void* realloc(void* p, std::size_t n) noexcept {
  Count();
  return __libc_realloc(p, n);
}
void free(void* p) noexcept { __libc_free(p); }
}

void* operator new(std::size_t n) {
  Count();
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }

namespace gtos::nn {
namespace {

TEST(AllocationTest, TrainingStepsValidationAndPredictionAllocateNothing) {
  const MlpSpec spec{{40, 2048, 1}, Activation::kLeakyRelu};
  Samples data;
  data.x = Matrix<float>::Random(40, 3000);
  data.y = Matrix<float>::Random(1, 3000);
  TrainOptions o;  // paper shape: batch 1024, 2 slices on 2 threads
  Trainer t(spec, o);
  t.InitParams();
  std::vector<int> idx(1024);
  Rng rng(1);
  for (int& i : idx) i = static_cast<int>(rng.UniformInt(3000));
  Matrix<float> pred(1, 3000);
  // The trainer's additions: Adam with weight decay, and a model with an output offset.
  TrainOptions owd = o;
  owd.adam.weight_decay = 0.01;
  Trainer twd(spec, owd);
  twd.InitParams();
  MlpModel model{spec, Standardizer::Identity(40), t.params(), Eigen::VectorXf::Ones(40), std::string(64, 'a'),
                 std::string(64, 'b')};
  Predictor predictor(model, 4);
  float out[4];
  // Warm-up: first use of the worker threads and of Eigen's kernels.
  t.Step(data, idx, 0.005);
  twd.Step(data, idx, 0.005);
  t.SumLoss(data);
  t.Predict(data.x, &pred);
  predictor.Predict(data.x.data(), 4, out);

  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 5; ++k) t.Step(data, idx, 0.005);
  t.Step(data, std::span<const int>(idx).subspan(0, 333), 0.005);  // a partial last batch
  for (int k = 0; k < 2; ++k) twd.Step(data, idx, 0.005);
  const double loss = t.SumLoss(data);
  t.Predict(data.x, &pred);
  for (int k = 0; k < 100; ++k) predictor.Predict(data.x.data(), 4, out);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(loss, 0.0);
  // The counter sees Eigen's and the standard library's allocations.
  g_counting = true;
  Eigen::VectorXf v(100);
  std::vector<int> w(3);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 2);
  EXPECT_EQ(v.size() + static_cast<Eigen::Index>(w.size()), 103);
}

}  // namespace
}  // namespace gtos::nn
