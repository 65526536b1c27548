#include "common/nn/plateau.h"

#include <algorithm>
#include <limits>

#include "common/core/error.h"

namespace gtos::nn {

ReduceLrOnPlateau::ReduceLrOnPlateau(PlateauOptions options, double initial_lr)
    : options_(options), lr_(initial_lr), best_(std::numeric_limits<double>::infinity()) {
  GTOS_CHECK(options.factor < 1.0 && options.factor >= 0.0, "ReduceLROnPlateau: factor must be in [0, 1)");
  GTOS_CHECK(options.patience >= 0 && options.cooldown >= 0, "ReduceLROnPlateau: negative patience or cooldown");
}

bool ReduceLrOnPlateau::IsBetter(double metric) const {
  return options_.relative ? metric < best_ * (1.0 - options_.threshold) : metric < best_ - options_.threshold;
}

double ReduceLrOnPlateau::Step(double metric) {
  ++last_epoch_;
  if (IsBetter(metric)) {
    best_ = metric;
    num_bad_epochs_ = 0;
  } else {
    ++num_bad_epochs_;
  }
  if (cooldown_counter_ > 0) {
    --cooldown_counter_;
    num_bad_epochs_ = 0;
  }
  if (num_bad_epochs_ > options_.patience) {
    const double new_lr = std::max(lr_ * options_.factor, options_.min_lr);
    if (lr_ - new_lr > options_.eps) lr_ = new_lr;
    cooldown_counter_ = options_.cooldown;
    num_bad_epochs_ = 0;
  }
  return lr_;
}

}  // namespace gtos::nn
