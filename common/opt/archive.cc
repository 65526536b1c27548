#include "common/opt/archive.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/core/error.h"
#include "common/opt/linalg.h"
#include "common/core/random.h"

namespace gtos::opt {

std::int64_t Archive::Add(GenomeRecord r) {
  const std::string who = "archive record (generation " + std::to_string(r.generation) +
                          ", index " + std::to_string(r.index) + ")";
  if (r.theta.empty()) throw Error(who + ": theta is empty");
  if (!records_.empty() && r.theta.size() != records_.front().theta.size())
    throw Error(who + ": theta has " + std::to_string(r.theta.size()) + " entries, the archive " +
                std::to_string(records_.front().theta.size()));
  for (double t : r.theta)
    if (!std::isfinite(t)) throw Error(who + ": theta is not finite");
  if (!std::isfinite(r.v[0]) || !std::isfinite(r.v[1]))
    throw Error(who + ": V = (f_agg, f_res) is not finite");
  if (!(r.crash_rate >= 0.0 && r.crash_rate <= 1.0) ||
      !(r.overtake_rate >= 0.0 && r.overtake_rate <= 1.0))
    throw Error(who + ": crash_rate and overtake_rate must be fractions in [0, 1]");
  const std::pair<int, int> key{r.generation, r.index};
  const auto it = std::lower_bound(keys_.begin(), keys_.end(), key);
  if (it != keys_.end() && *it == key) throw Error(who + ": already archived; add each genome once");
  keys_.insert(it, key);
  r.id = static_cast<std::int64_t>(records_.size());
  records_.push_back(std::move(r));
  return records_.back().id;
}

Eigen::MatrixXd Archive::ObjectiveSpace() const {
  Eigen::MatrixXd v(size(), 2);
  for (int i = 0; i < size(); ++i) {
    v(i, 0) = records_[static_cast<std::size_t>(i)].v[0];
    v(i, 1) = records_[static_cast<std::size_t>(i)].v[1];
  }
  return v;
}

namespace {

double Dist2(const Point2& a, const Point2& b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1];
  return dx * dx + dy * dy;
}

}  // namespace

int Archive::Nearest(const Point2& v) const {
  if (records_.empty()) throw Error("inverse map: the archive is empty; evaluate a population first");
  int best = 0;
  double best_d = Dist2(records_[0].v, v);
  for (int i = 1; i < size(); ++i) {
    const double d = Dist2(records_[static_cast<std::size_t>(i)].v, v);
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

int Archive::Nearest(const Point2& v, std::span<const int> candidates) const {
  if (candidates.empty()) throw Error("inverse map: the candidate set is empty");
  int best = -1;
  double best_d = 0.0;
  for (int id : candidates) {
    if (id < 0 || id >= size())
      throw Error("inverse map: candidate id " + std::to_string(id) + " is not in the archive");
    const double d = Dist2(records_[static_cast<std::size_t>(id)].v, v);
    if (best < 0 || d < best_d || (d == best_d && id < best)) {
      best_d = d;
      best = id;
    }
  }
  return best;
}

void SetsOptions::Validate() const {
  if (!(d_near >= 0.0) || !std::isfinite(d_near))
    throw Error("sets.d_near = " + std::to_string(d_near) + ": must be finite and >= 0");
  for (const double s : scale) {
    if (!(s > 0.0) || !std::isfinite(s)) throw Error("sets.scale: per-axis scales must be finite and > 0");
  }
  dpp.Validate();
}

Eigen::MatrixXd ScaledObjectiveSpace(const Archive& archive, VScaling scaling, const Point2& scale) {
  Eigen::MatrixXd v = archive.ObjectiveSpace();
  if (scaling == VScaling::kGiven) {
    for (Eigen::Index c = 0; c < 2; ++c) v.col(c) /= scale[static_cast<std::size_t>(c)];
  }
  if (scaling == VScaling::kMinMax && v.rows() > 0) {
    for (Eigen::Index c = 0; c < 2; ++c) {
      const double range = MaxOf(v.col(c)) - MinOf(v.col(c));
      v.col(c) /= range > 0.0 ? range : 1.0;
    }
  }
  return v;
}

PopulationSets ComputeSets(const Archive& archive, const SetsOptions& options) {
  options.Validate();
  if (archive.size() == 0) throw Error("sets: the archive (P_all) is empty");
  const Eigen::MatrixXd v = ScaledObjectiveSpace(archive, options.scaling, options.scale);
  PopulationSets sets;
  sets.pareto = ParetoFront(-v);  // both basis functions are maximized
  sets.near_optimal = NearOptimal(v, sets.pareto, options.d_near);
  Eigen::MatrixXd near(static_cast<Eigen::Index>(sets.near_optimal.size()), 2);
  for (std::size_t i = 0; i < sets.near_optimal.size(); ++i)
    near.row(static_cast<Eigen::Index>(i)) = v.row(sets.near_optimal[i]);
  Rng rng(options.seed);
  for (const std::vector<int>& subset : DisjointKDppSubsets(near, options.dpp, &rng)) {
    std::vector<int> ids;
    for (int i : subset) ids.push_back(sets.near_optimal[static_cast<std::size_t>(i)]);
    sets.dpp.push_back(std::move(ids));
  }
  return sets;
}

}  // namespace gtos::opt
