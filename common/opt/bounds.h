// Box bounds for optimizers that search an unbounded normalized space.
//
// An optimizer works on u ∈ ℝⁿ; the point it evaluates is x = lo + (hi − lo) ⊙ fold(u), where
// fold reflects every coordinate into [0, 1] (a triangle wave of period 2: fold(u) = u on [0,1],
// 2 − u on [1,2], periodic). So every candidate is feasible, no candidate is resampled or
// penalised, and the map is continuous and piecewise linear with unit slope, which keeps the
// step-size adaptation meaningful near a bound (an optimum on a bound is reached from both sides).
// Normalizing by (hi − lo) gives every coordinate the same scale, so one σ fits all of θ.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

namespace gtos::opt {

class BoxTransform {
 public:
  // lower, upper: (n); requires lower[i] < upper[i], finite. Throws gtos::Error otherwise.
  BoxTransform(std::vector<double> lower, std::vector<double> upper);

  int dimension() const { return static_cast<int>(lower_.size()); }
  const std::vector<double>& lower() const { return lower_; }
  const std::vector<double>& upper() const { return upper_; }

  // Reflection of one coordinate into [0, 1].
  static double Fold(double u);
  // Normalized u (n) → physical x (n), always inside the box. Writes into caller memory.
  void ToPhysical(std::span<const double> u, std::span<double> x) const;
  Eigen::VectorXd ToPhysical(const Eigen::VectorXd& u) const;
  // Physical x inside the box → the u ∈ [0,1]ⁿ with ToPhysical(u) = x (up to rounding).
  // Throws gtos::Error (naming `what`) when x is outside the box.
  Eigen::VectorXd ToNormalized(const Eigen::VectorXd& x, const char* what = "x0") const;

 private:
  std::vector<double> lower_, upper_;
};

// The planner's θ box (docs/method.md#policies-and-the-planner: θ0 = γ): θ = [γ, w_mc, w_al, w_hys,
// w_do, w_co, w_v1, w_v2], γ ∈ [0.6, 1.0], the seven weights ∈ [1, 10].
BoxTransform PlannerThetaBox();

}  // namespace gtos::opt
