#include "common/opt/bounds.h"

#include <cmath>
#include <string>

#include "common/core/error.h"

namespace gtos::opt {

BoxTransform::BoxTransform(std::vector<double> lower, std::vector<double> upper)
    : lower_(std::move(lower)), upper_(std::move(upper)) {
  if (lower_.empty() || lower_.size() != upper_.size())
    throw Error("bounds: lower has " + std::to_string(lower_.size()) + " entries and upper " +
                std::to_string(upper_.size()) + "; give one non-empty pair per coordinate");
  for (std::size_t i = 0; i < lower_.size(); ++i) {
    if (!std::isfinite(lower_[i]) || !std::isfinite(upper_[i]) || !(lower_[i] < upper_[i]))
      throw Error("bounds[" + std::to_string(i) + "]: need finite lower < upper, got [" +
                  std::to_string(lower_[i]) + ", " + std::to_string(upper_[i]) + "]");
  }
}

double BoxTransform::Fold(double u) {
  // Period 2; r ∈ [0, 2). Exact for |u| < 2^52.
  double r = u - 2.0 * std::floor(0.5 * u);
  if (r >= 2.0) r = 0.0;  // rounding of a tiny negative u
  return r <= 1.0 ? r : 2.0 - r;
}

void BoxTransform::ToPhysical(std::span<const double> u, std::span<double> x) const {
  GTOS_CHECK(u.size() == lower_.size() && x.size() == lower_.size(), "dimension mismatch");
  for (std::size_t i = 0; i < lower_.size(); ++i) {
    const double v = lower_[i] + (upper_[i] - lower_[i]) * Fold(u[i]);
    x[i] = v < lower_[i] ? lower_[i] : (v > upper_[i] ? upper_[i] : v);
  }
}

Eigen::VectorXd BoxTransform::ToPhysical(const Eigen::VectorXd& u) const {
  Eigen::VectorXd x(u.size());
  ToPhysical(std::span<const double>(u.data(), static_cast<std::size_t>(u.size())),
             std::span<double>(x.data(), static_cast<std::size_t>(x.size())));
  return x;
}

Eigen::VectorXd BoxTransform::ToNormalized(const Eigen::VectorXd& x, const char* what) const {
  if (x.size() != dimension())
    throw Error(std::string(what) + ": has " + std::to_string(x.size()) + " entries, the box " +
                std::to_string(dimension()));
  Eigen::VectorXd u(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!(x[i] >= lower_[k] && x[i] <= upper_[k]))
      throw Error(std::string(what) + "[" + std::to_string(i) + "] = " + std::to_string(x[i]) +
                  " is outside the box [" + std::to_string(lower_[k]) + ", " +
                  std::to_string(upper_[k]) + "]; move it inside");
    u[i] = (x[i] - lower_[k]) / (upper_[k] - lower_[k]);
  }
  return u;
}

BoxTransform PlannerThetaBox() {
  std::vector<double> lo(8, 1.0), hi(8, 10.0);
  lo[0] = 0.6;
  hi[0] = 1.0;
  return BoxTransform(std::move(lo), std::move(hi));
}

}  // namespace gtos::opt
