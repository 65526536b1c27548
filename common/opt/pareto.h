// Pareto utilities for minimization (docs/algorithms.md#pareto-fronts-and-hypervolume). Objective
// vectors are the rows of an
// (n_points x m) matrix. a ≺ b (a dominates b) ⇔ a_j ≤ b_j for all j and a_j < b_j for some j;
// identical points do not dominate each other. Index lists are ascending unless stated.
#pragma once

#include <array>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace gtos::opt {

using Point2 = std::array<double, 2>;

bool Dominates(std::span<const double> a, std::span<const double> b);
// Row a of f dominates row b.
bool Dominates(const Eigen::MatrixXd& f, Eigen::Index a, Eigen::Index b);

// Deb et al. (2002) fast non-dominated sort, O(m n²): fronts[0] is the Pareto front, fronts[k]
// the points dominated only by points of earlier fronts. Every index appears exactly once.
std::vector<std::vector<int>> NonDominatedSort(const Eigen::MatrixXd& f);

// The first front (non-dominated rows, duplicates of a front point included). For m = 2 a sort
// and sweep, O(n log n) (Kung et al.); otherwise pairwise, O(m n²).
std::vector<int> ParetoFront(const Eigen::MatrixXd& f);

// Exact hypervolume of the rows of f (n x 2) with respect to ref: the area dominated by the set
// and bounded by ref. Points with f_1 ≥ ref_1 or f_2 ≥ ref_2 contribute nothing (filtered first,
// docs/algorithms.md#pareto-fronts-and-hypervolume). Dominated points and duplicates contribute
// nothing. O(n log n).
double Hypervolume2D(const Eigen::MatrixXd& f, const Point2& ref);
double Hypervolume2D(std::span<const Point2> points, const Point2& ref);

// Exclusive hypervolume contribution HV(S) − HV(S∖{i}) of each point of a mutually
// non-dominated set S = rows `members` of f (n x 2), in the order of `members`, with respect to
// ref (points not strictly inside ref contribute 0). A coordinate of ref may be +inf: then the
// extreme point on that side contributes +inf.
std::vector<double> HypervolumeContributions2D(const Eigen::MatrixXd& f,
                                               std::span<const int> members, const Point2& ref);

// Near-optimal set: the rows i of v (n x m) whose Euclidean distance to the nearest row of
// `front` is ≤ d_near (docs/choices.md#the-sets: distance to the front's points, not to
// a piecewise-linear interpolation). Front points are included (distance 0). O(n |front| m).
std::vector<int> NearOptimal(const Eigen::MatrixXd& v, std::span<const int> front, double d_near);

}  // namespace gtos::opt
