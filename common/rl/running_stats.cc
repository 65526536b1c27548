#include "common/rl/running_stats.h"

#include <algorithm>
#include <cmath>

#include "common/core/error.h"

namespace gtos::rl {
namespace {

// mean, var, count ← the merge with (batch_mean, batch_var, batch_count); numpy's order.
void MergeMoments(double* mean, double* var, double count, double batch_mean, double batch_var, double batch_count) {
  const double delta = batch_mean - *mean;
  const double tot = count + batch_count;
  const double new_mean = *mean + delta * batch_count / tot;
  const double m_a = *var * count;
  const double m_b = batch_var * batch_count;
  const double m2 = m_a + m_b + delta * delta * count * batch_count / tot;
  *mean = new_mean;
  *var = m2 / tot;
}

}  // namespace

void RunningMeanStd::Update(std::span<const float> x) {
  GTOS_CHECK(static_cast<int>(x.size()) == dim(), "sample size differs from the statistics'");
  for (std::size_t i = 0; i < x.size(); ++i) MergeMoments(&mean[i], &var[i], count, static_cast<double>(x[i]), 0.0, 1.0);
  count += 1.0;
}

void RunningMeanStd::Update(double x) {
  GTOS_CHECK(dim() == 1, "scalar update of vector statistics");
  MergeMoments(&mean[0], &var[0], count, x, 0.0, 1.0);
  count += 1.0;
}

void RunningMeanStd::Merge(const RunningMeanStd& o) {
  GTOS_CHECK(o.dim() == dim(), "merging statistics of different sizes");
  for (std::size_t i = 0; i < mean.size(); ++i) MergeMoments(&mean[i], &var[i], count, o.mean[i], o.var[i], o.count);
  count += o.count;
}

void ObsNormalizer::UpdateAndApply(std::span<float> obs) {
  rms_.Update(obs);
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const double z = (static_cast<double>(obs[i]) - rms_.mean[i]) / std::sqrt(rms_.var[i] + kNormEpsilon);
    obs[i] = static_cast<float>(std::clamp(z, -clip_, clip_));
  }
}

double RewardNormalizer::Apply(double reward, bool terminated) {
  ret_ = ret_ * gamma_ * (terminated ? 0.0 : 1.0) + reward;
  rms_.Update(ret_);
  const double r = reward / std::sqrt(rms_.var[0] + kNormEpsilon);
  return std::clamp(r, -clip_, clip_);
}

}  // namespace gtos::rl
