// Feature standardization stored with the model: x' = (x − mean) / scale per feature, in float,
// the same operation at training and at inference. mean and scale come from the training split
// (population standard deviation, accumulated in double); a feature whose deviation is below
// 1e-6 · max(1, |mean|) (constant in the training data: padding, masks) gets scale 1.
#pragma once

#include <cstddef>
#include <span>

#include <Eigen/Core>

namespace gtos::nn {

struct Standardizer {
  Eigen::VectorXf mean;   // (features)
  Eigen::VectorXf scale;  // (features), > 0

  // The identity on `features` columns.
  static Standardizer Identity(int features);
  // From the rows whose indices are given, of a row-major (rows x features) array.
  static Standardizer Fit(std::span<const float> rows_major, int features, std::span<const int> rows);

  int features() const { return static_cast<int>(mean.size()); }
  // out = (in − mean) / scale, both `features` floats (may alias).
  void Apply(const float* in, float* out) const;
  bool operator==(const Standardizer& o) const { return mean == o.mean && scale == o.scale; }
};

}  // namespace gtos::nn
