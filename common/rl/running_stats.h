// The two normalizing wrappers of CleanRL's ppo_continuous_action.py (gymnasium 0.29's
// NormalizeObservation and NormalizeReward, each followed by a clip to ±10), per environment:
//  * RunningMeanStd: mean 0, var 1, count 1e-4 at the start; each update merges one sample with
//    the parallel-variance formula (Chan et al.), in double;
//  * observations: update with the raw observation, then (x − mean)/√(var + 1e-8), clipped;
//  * rewards: R ← R·γ·(1 − terminated) + r, update with R, then r/√(var_R + 1e-8), clipped
//    (R is reset by termination only, as gymnasium does).
// A policy is saved with the observation statistics of all environments merged (Merge).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace gtos::rl {

struct RunningMeanStd {
  std::vector<double> mean, var;
  double count = 1e-4;

  RunningMeanStd() = default;
  explicit RunningMeanStd(int dim) : mean(static_cast<std::size_t>(dim), 0.0), var(static_cast<std::size_t>(dim), 1.0) {}
  int dim() const { return static_cast<int>(mean.size()); }
  // One sample (batch of 1, batch variance 0).
  void Update(std::span<const float> x);
  void Update(double x);  // dim 1
  // Merges another's statistics into this one (the same formula with the other's count).
  void Merge(const RunningMeanStd& o);
};

inline constexpr double kNormEpsilon = 1e-8;

class ObsNormalizer {
 public:
  ObsNormalizer() = default;
  ObsNormalizer(int dim, double clip) : rms_(dim), clip_(clip) {}
  // Updates the statistics with obs and writes its normalized, clipped form over it.
  void UpdateAndApply(std::span<float> obs);
  const RunningMeanStd& stats() const { return rms_; }

 private:
  RunningMeanStd rms_;
  double clip_ = 10.0;
};

class RewardNormalizer {
 public:
  RewardNormalizer() = default;
  RewardNormalizer(double gamma, double clip) : rms_(1), gamma_(gamma), clip_(clip) {}
  double Apply(double reward, bool terminated);

 private:
  RunningMeanStd rms_;
  double gamma_ = 0.99, clip_ = 10.0, ret_ = 0.0;
};

}  // namespace gtos::rl
