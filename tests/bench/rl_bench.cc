// PPO throughput (issue 15), environment steps per second of whole training (rollouts + GAE +
// updates), on 2 threads:
//  - BM_PpoCartPole: CleanRL ppo.py's defaults on CartPole-v1 (4 envs x 128 steps, 4 epochs of 4
//    minibatches, 64-64 tanh) for 100 iterations (51,200 steps). CleanRL's own ppo.py on this
//    machine kind: 1,088-1,971 steps/s (docs/references.md#cleanrl-ppo).
//  - BM_RacingEnvStep/mode: the F1TENTH racing env alone (0.05 s steps, 84-beam scans), random
//    actions, one thread.
//  - BM_PpoRacingIteration/mode: one iteration at the paper's shape on Spielberg (7 envs x 1000
//    steps, then 10 epochs of 35 minibatches continuous / 4 epochs of 4 discrete).
//   build/bin/rl_bench --benchmark_format=json
#include <benchmark/benchmark.h>

#include <chrono>

#include "common/rl/cartpole.h"
#include "common/rl/ppo.h"
#include "common/rl/racing_env.h"
#include "tests/support/test_paths.h"

namespace gtos::rl {
namespace {

const TrackModel& Spielberg() {
  static const TrackModel t = TrackModel::Load(testing::TrackDir("Spielberg"));
  return t;
}

void BM_PpoCartPole(benchmark::State& state) {
  std::int64_t steps = 0;
  double seconds = 0.0;
  for (auto _ : state) {
    PpoConfig c = PpoConfig::CleanRlDiscrete();
    c.total_steps = 100 * c.batch_size();
    PpoTrainer t(c, [](int) { return std::make_unique<CartPole>(); });
    const auto t0 = std::chrono::steady_clock::now();
    TrainPpo(&t, {});
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    steps += t.global_step();
  }
  state.counters["steps_per_s"] = static_cast<double>(steps) / seconds;
}
BENCHMARK(BM_PpoCartPole)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

void BM_RacingEnvStep(benchmark::State& state) {
  RacingEnvConfig c;
  c.mode = state.range(0) == 0 ? RacingMode::kContinuous : RacingMode::kDiscrete;
  RacingEnv env(Spielberg(), c);
  env.Seed(1);
  std::vector<float> obs(84), a(2);
  env.Reset(obs);
  Rng rng(2);
  for (auto _ : state) {
    a[0] = static_cast<float>(rng.Uniform(-0.3, 0.3));
    a[1] = static_cast<float>(rng.Uniform(-0.4, -0.2));
    const StepResult r = env.Step(static_cast<int>(rng.UniformInt(3)), c.mode == RacingMode::kDiscrete ? std::span<const float>() : a, obs);
    if (r.terminated || r.truncated) env.Reset(obs);
    benchmark::DoNotOptimize(obs.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(RacingModeName(c.mode));
}
BENCHMARK(BM_RacingEnvStep)->Arg(0)->Arg(1);

void BM_PpoRacingIteration(benchmark::State& state) {
  const bool cont = state.range(0) == 0;
  RacingEnvConfig ec;
  ec.mode = cont ? RacingMode::kContinuous : RacingMode::kDiscrete;
  const PpoConfig c = PpoConfig::PaperRacing(cont);
  PpoTrainer t(c, [&](int) { return std::make_unique<RacingEnv>(Spielberg(), ec); });
  double rollout = 0.0, update = 0.0;
  std::int64_t steps = 0;
  for (auto _ : state) {
    const IterationStats s = t.Iterate();
    rollout += s.rollout_s;
    update += s.update_s;
    steps += c.batch_size();
  }
  state.counters["steps_per_s"] = static_cast<double>(steps) / (rollout + update);
  state.counters["rollout_s"] = rollout / static_cast<double>(state.iterations());
  state.counters["update_s"] = update / static_cast<double>(state.iterations());
  state.SetLabel(cont ? "continuous" : "discrete");
}
BENCHMARK(BM_PpoRacingIteration)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

}  // namespace
}  // namespace gtos::rl

BENCHMARK_MAIN();
