// Training steps, validation and prediction allocate nothing once the Trainer and Predictor
// exist: malloc/calloc/realloc (what Eigen uses) and the global operator new are counted
// (tests/support/alloc_counter.h).
#include <gtest/gtest.h>

#include "common/core/random.h"
#include "common/nn/model_file.h"
#include "common/nn/train.h"
#include "tests/support/alloc_counter.h"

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

  testing::StartCountingAllocations();
  for (int k = 0; k < 5; ++k) t.Step(data, idx, 0.005);
  t.Step(data, std::span<const int>(idx).subspan(0, 333), 0.005);  // a partial last batch
  for (int k = 0; k < 2; ++k) twd.Step(data, idx, 0.005);
  const double loss = t.SumLoss(data);
  t.Predict(data.x, &pred);
  for (int k = 0; k < 100; ++k) predictor.Predict(data.x.data(), 4, out);
  EXPECT_EQ(testing::StopCountingAllocations(), 0);
  EXPECT_GT(loss, 0.0);
  // The counter sees Eigen's and the standard library's allocations.
  testing::StartCountingAllocations();
  Eigen::VectorXf v(100);
  std::vector<int> w(3);
  EXPECT_EQ(testing::StopCountingAllocations(), 2);
  EXPECT_EQ(v.size() + static_cast<Eigen::Index>(w.size()), 103);
}

}  // namespace
}  // namespace gtos::nn
