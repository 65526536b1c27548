#include "common/nn/standardizer.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/core/error.h"

namespace gtos::nn {

Standardizer Standardizer::Identity(int features) {
  return Standardizer{Eigen::VectorXf::Zero(features), Eigen::VectorXf::Ones(features)};
}

Standardizer Standardizer::Fit(std::span<const float> x, int features, std::span<const int> rows) {
  GTOS_CHECK(features > 0 && x.size() % static_cast<std::size_t>(features) == 0, "feature array shape");
  GTOS_CHECK(!rows.empty(), "standardizer needs at least one row");
  const auto f = static_cast<std::size_t>(features);
  std::vector<double> sum(f, 0.0), sq(f, 0.0);
  for (int r : rows) {
    const float* row = x.data() + static_cast<std::size_t>(r) * f;
    for (std::size_t j = 0; j < f; ++j) sum[j] += row[j];
  }
  const double n = static_cast<double>(rows.size());
  std::vector<double> mean(f);
  for (std::size_t j = 0; j < f; ++j) mean[j] = sum[j] / n;
  for (int r : rows) {
    const float* row = x.data() + static_cast<std::size_t>(r) * f;
    for (std::size_t j = 0; j < f; ++j) {
      const double d = row[j] - mean[j];
      sq[j] += d * d;
    }
  }
  Standardizer s = Identity(features);
  for (std::size_t j = 0; j < f; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    const double sd = std::sqrt(sq[j] / n);
    s.mean[i] = static_cast<float>(mean[j]);
    s.scale[i] = sd < 1e-6 * std::max(1.0, std::abs(mean[j])) ? 1.0f : static_cast<float>(sd);
  }
  return s;
}

void Standardizer::Apply(const float* in, float* out) const {
  const Eigen::Index f = mean.size();
  Eigen::Map<Eigen::ArrayXf>(out, f) = (Eigen::Map<const Eigen::ArrayXf>(in, f) - mean.array()) / scale.array();
}

}  // namespace gtos::nn
