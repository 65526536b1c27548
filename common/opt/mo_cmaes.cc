#include "common/opt/mo_cmaes.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include "common/core/error.h"
#include "common/opt/linalg.h"
#include "common/core/random.h"
#include "common/opt/exact_json.h"

namespace gtos::opt {

namespace ej = exact_json;

void MoCmaesOptions::Validate() const {
  BoxTransform box(lower, upper);  // throws for a bad box
  if (mu < 2) throw Error("mo_cmaes.mu = " + std::to_string(mu) + ": must be >= 2");
  if (!(sigma0 > 0.0 && sigma0 <= 1.0))
    throw Error("mo_cmaes.sigma0 = " + std::to_string(sigma0) +
                ": must be in (0, 1] (box widths; try 0.2)");
  if (!initial_points.empty()) {
    if (initial_points.size() != static_cast<std::size_t>(mu))
      throw Error("mo_cmaes.initial_points: " + std::to_string(initial_points.size()) +
                  " points for mu = " + std::to_string(mu) + "; give mu points or none");
    for (std::size_t k = 0; k < initial_points.size(); ++k) {
      const std::string what = "mo_cmaes.initial_points[" + std::to_string(k) + "]";
      box.ToNormalized(Eigen::Map<const Eigen::VectorXd>(
                           initial_points[k].data(),
                           static_cast<Eigen::Index>(initial_points[k].size())),
                       what.c_str());
    }
  }
  if (!std::isfinite(reference_point[0]) || !std::isfinite(reference_point[1]))
    throw Error("mo_cmaes.reference_point: must be finite (an upper bound of both objectives)");
}

MoCmaes::MoCmaes(const MoCmaesOptions& options) : options_(options) {
  options_.Validate();
  InitDerived();
  SampleGeneration();
}

void MoCmaes::InitDerived() {
  box_.clear();
  box_.emplace_back(options_.lower, options_.upper);
  n_ = box_[0].dimension();
  const double n = n_, lambda = 1.0;
  p_target_ = 1.0 / (5.0 + std::sqrt(lambda) / 2.0);
  c_p_ = p_target_ * lambda / (2.0 + p_target_ * lambda);
  d_ = 1.0 + n / (2.0 * lambda);
  c_c_ = 2.0 / (n + 2.0);
  c_cov_ = 2.0 / (n * n + 6.0);
}

void MoCmaes::Factor(Individual* ind) const {
  Eigen::LLT<Eigen::MatrixXd> llt(ind->c);
  if (llt.info() != Eigen::Success) {
    // A covariance that lost definiteness to rounding: restart its shape, keep σ (a numerical
    // blow-up is data, not a crash).
    ind->c = Eigen::MatrixXd::Identity(n_, n_);
    ind->pc.setZero();
    ind->a = Eigen::MatrixXd::Identity(n_, n_);
    return;
  }
  ind->a = llt.matrixL();
}

void MoCmaes::SampleGeneration() {
  const int mu = options_.mu;
  Rng rng(DeriveSeed(options_.seed, static_cast<std::uint64_t>(generation_)));
  offspring_.resize(static_cast<std::size_t>(mu));
  for (int k = 0; k < mu; ++k) {
    Individual& off = offspring_[static_cast<std::size_t>(k)];
    if (generation_ == 0) {
      if (options_.initial_points.empty()) {
        off.u.resize(n_);
        for (int i = 0; i < n_; ++i) off.u[i] = rng.Uniform();
      } else {
        const auto& p = options_.initial_points[static_cast<std::size_t>(k)];
        off.u = box_[0].ToNormalized(
            Eigen::Map<const Eigen::VectorXd>(p.data(), static_cast<Eigen::Index>(p.size())));
      }
      off.p_succ = p_target_;
      off.sigma = options_.sigma0;
      off.pc = Eigen::VectorXd::Zero(n_);
      off.c = Eigen::MatrixXd::Identity(n_, n_);
      off.step = Eigen::VectorXd::Zero(n_);
      Factor(&off);
    } else {
      const Individual& parent = parents_[static_cast<std::size_t>(k)];
      off = parent;
      Eigen::VectorXd z(n_);
      for (int i = 0; i < n_; ++i) z[i] = rng.Normal();
      off.step = parent.a * z;
      off.u = parent.u + parent.sigma * off.step;
    }
    off.f = {0.0, 0.0};
  }
  told_.assign(static_cast<std::size_t>(mu), 0);
  pending_ = mu;
}

Eigen::VectorXd MoCmaes::Candidate(int index) const {
  Eigen::VectorXd x(n_);
  Candidate(index, std::span<double>(x.data(), static_cast<std::size_t>(n_)));
  return x;
}

void MoCmaes::Candidate(int index, std::span<double> x) const {
  if (index < 0 || index >= options_.mu)
    throw Error("mo_cmaes candidate index " + std::to_string(index) + ": must be in [0, " +
                std::to_string(options_.mu) + ")");
  const Eigen::VectorXd& u = offspring_[static_cast<std::size_t>(index)].u;
  box_[0].ToPhysical(std::span<const double>(u.data(), static_cast<std::size_t>(n_)), x);
}

bool MoCmaes::told(int index) const {
  GTOS_CHECK(index >= 0 && index < options_.mu, "index out of range");
  return told_[static_cast<std::size_t>(index)] != 0;
}

bool MoCmaes::Tell(int generation, int index, const Point2& f) {
  if (generation != generation_)
    throw Error("mo_cmaes tell: result for generation " + std::to_string(generation) +
                " but generation " + std::to_string(generation_) +
                " is being evaluated; drop stale results");
  if (index < 0 || index >= options_.mu)
    throw Error("mo_cmaes tell: index " + std::to_string(index) + " outside [0, " +
                std::to_string(options_.mu) + ")");
  if (!std::isfinite(f[0]) || !std::isfinite(f[1]))
    throw Error("mo_cmaes tell: objectives of index " + std::to_string(index) +
                " are not finite; report a failed evaluation as a finite penalty");
  const auto k = static_cast<std::size_t>(index);
  if (told_[k])
    throw Error("mo_cmaes tell: index " + std::to_string(index) + " of generation " +
                std::to_string(generation) + " was already told; tell each result once");
  told_[k] = 1;
  offspring_[k].f = f;
  if (--pending_ > 0) return false;
  Complete();
  return true;
}

void MoCmaes::UpdateStepSize(Individual* ind, double success) const {
  ind->p_succ = (1.0 - c_p_) * ind->p_succ + c_p_ * success;
  ind->sigma *= std::exp((ind->p_succ - p_target_) / (d_ * (1.0 - p_target_)));
}

void MoCmaes::UpdateCovariance(Individual* ind) const {
  constexpr double kPThresh = 0.44;
  if (ind->p_succ < kPThresh) {
    ind->pc = (1.0 - c_c_) * ind->pc + std::sqrt(c_c_ * (2.0 - c_c_)) * ind->step;
    ind->c = (1.0 - c_cov_) * ind->c + c_cov_ * (ind->pc * ind->pc.transpose());
  } else {
    ind->pc = (1.0 - c_c_) * ind->pc;
    ind->c = (1.0 - c_cov_) * ind->c +
             c_cov_ * (ind->pc * ind->pc.transpose() + c_c_ * (2.0 - c_c_) * ind->c);
  }
  for (int col = 0; col < n_; ++col)
    for (int row = col + 1; row < n_; ++row) ind->c(row, col) = ind->c(col, row);
}

void MoCmaes::AddToArchiveFront(const Point2& f) {
  for (const Point2& q : archive_front_)
    if (q == f || Dominates(q, f)) return;
  std::erase_if(archive_front_, [&](const Point2& q) { return Dominates(f, q); });
  archive_front_.insert(std::lower_bound(archive_front_.begin(), archive_front_.end(), f), f);
}

void MoCmaes::Record() {
  MoGenerationRecord r;
  r.generation = generation_;
  r.evaluations = evaluations_;
  r.population_hypervolume = Hypervolume2D(PopulationObjectives(), options_.reference_point);
  r.archive_hypervolume = Hypervolume2D(archive_front_, options_.reference_point);
  r.archive_front_size = static_cast<int>(archive_front_.size());
  history_.push_back(r);
}

void MoCmaes::Complete() {
  const int mu = options_.mu;
  for (const Individual& off : offspring_) AddToArchiveFront(off.f);
  evaluations_ += mu;
  if (generation_ == 0) {
    parents_ = offspring_;
  } else {
    // Q = parents (0..μ−1) then offspring (μ..2μ−1).
    Eigen::MatrixXd f(2 * mu, 2);
    for (int k = 0; k < mu; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      f(k, 0) = parents_[kk].f[0];
      f(k, 1) = parents_[kk].f[1];
      f(mu + k, 0) = offspring_[kk].f[0];
      f(mu + k, 1) = offspring_[kk].f[1];
    }
    std::vector<char> selected(static_cast<std::size_t>(2 * mu), 0);
    int room = mu;
    const Point2 ref = options_.reference_point;
    // Contribution w.r.t. the reference point; a point outside the reference box has none and
    // ranks by how far outside it lies (negative), so selection still pulls it inwards.
    auto contributions = [&](const std::vector<int>& members) {
      std::vector<double> c = HypervolumeContributions2D(f, members, ref);
      for (std::size_t s = 0; s < members.size(); ++s) {
        const double out = std::max(0.0, f(members[s], 0) - ref[0]) +
                           std::max(0.0, f(members[s], 1) - ref[1]);
        if (out > 0.0) c[s] = -out;
      }
      return c;
    };
    std::vector<std::vector<int>> fronts = NonDominatedSort(f);
    // Selection order for the parent-based success rule: rank, then contribution in the front.
    std::vector<int> rank(static_cast<std::size_t>(2 * mu), 0);
    std::vector<double> share(static_cast<std::size_t>(2 * mu), 0.0);
    for (std::size_t r = 0; r < fronts.size(); ++r) {
      const std::vector<double> contrib = contributions(fronts[r]);
      for (std::size_t s = 0; s < fronts[r].size(); ++s) {
        rank[static_cast<std::size_t>(fronts[r][s])] = static_cast<int>(r);
        share[static_cast<std::size_t>(fronts[r][s])] = contrib[s];
      }
    }
    for (std::vector<int>& front : fronts) {
      if (room == 0) break;
      // Reduce the front that does not fit by the least hypervolume contributor, one at a time.
      while (static_cast<int>(front.size()) > room) {
        const std::vector<double> contrib = contributions(front);
        std::size_t worst = 0;
        for (std::size_t s = 1; s < front.size(); ++s) {
          // Least contribution; among equal ones the higher index goes (parents before offspring).
          if (contrib[s] < contrib[worst] || (contrib[s] == contrib[worst] && front[s] > front[worst]))
            worst = s;
        }
        front.erase(front.begin() + static_cast<std::ptrdiff_t>(worst));
      }
      for (int i : front) selected[static_cast<std::size_t>(i)] = 1;
      room -= static_cast<int>(front.size());
    }
    for (int k = 0; k < mu; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      const auto o = static_cast<std::size_t>(mu + k);
      const bool better = rank[o] < rank[kk] || (rank[o] == rank[kk] && share[o] > share[kk]);
      const bool ok = options_.success == MoSuccess::kParentBased ? better : selected[o] != 0;
      const double success = ok ? 1.0 : 0.0;
      UpdateStepSize(&parents_[kk], success);
      UpdateStepSize(&offspring_[kk], success);
      UpdateCovariance(&offspring_[kk]);
      Factor(&offspring_[kk]);
    }
    std::vector<Individual> next;
    next.reserve(static_cast<std::size_t>(mu));
    for (int i = 0; i < 2 * mu; ++i) {
      if (!selected[static_cast<std::size_t>(i)]) continue;
      next.push_back(i < mu ? std::move(parents_[static_cast<std::size_t>(i)])
                            : std::move(offspring_[static_cast<std::size_t>(i - mu)]));
    }
    GTOS_CHECK(static_cast<int>(next.size()) == mu, "selection must keep mu individuals");
    parents_ = std::move(next);
  }
  // The folded objective is periodic (period 2) in each u_i: keep every u in [−1, 1) (an exact
  // symmetry), and cap each σ·max √C_ii at one box width (see Cmaes::Update).
  for (Individual& p : parents_) {
    for (int i = 0; i < n_; ++i) p.u[i] -= 2.0 * std::floor(0.5 * (p.u[i] + 1.0));
    const double widest = p.sigma * std::sqrt(MaxOf(p.c.diagonal()));
    if (widest > 1.0) p.sigma /= widest;
  }
  Record();
  ++generation_;
  SampleGeneration();
}

Eigen::MatrixXd MoCmaes::PopulationPoints() const {
  Eigen::MatrixXd x(static_cast<Eigen::Index>(parents_.size()), n_);
  for (std::size_t k = 0; k < parents_.size(); ++k)
    x.row(static_cast<Eigen::Index>(k)) = box_[0].ToPhysical(parents_[k].u).transpose();
  return x;
}

Eigen::MatrixXd MoCmaes::PopulationObjectives() const {
  Eigen::MatrixXd f(static_cast<Eigen::Index>(parents_.size()), 2);
  for (std::size_t k = 0; k < parents_.size(); ++k) {
    f(static_cast<Eigen::Index>(k), 0) = parents_[k].f[0];
    f(static_cast<Eigen::Index>(k), 1) = parents_[k].f[1];
  }
  return f;
}

std::vector<double> MoCmaes::PopulationSigmas() const {
  std::vector<double> s;
  for (const Individual& p : parents_) s.push_back(p.sigma);
  return s;
}

void MoCmaes::SetReferencePoint(const Point2& reference) {
  if (!history_.empty()) throw Error("mo_cmaes: the reference point is fixed once generation 0 is complete");
  MoCmaesOptions o = options_;
  o.reference_point = reference;
  o.Validate();
  options_ = o;
}

std::string MoCmaes::SaveState() const {
  nlohmann::json j;
  j["format"] = "gtos.mo_cmaes.v1";
  nlohmann::json init = nlohmann::json::array();
  for (const auto& p : options_.initial_points) init.push_back(ej::Doubles(p));
  j["options"] = {{"lower", ej::Doubles(options_.lower)},
                  {"upper", ej::Doubles(options_.upper)},
                  {"mu", options_.mu},
                  {"sigma0", ej::Double(options_.sigma0)},
                  {"initial_points", init},
                  {"seed", ej::U64(options_.seed)},
                  {"reference_point", {ej::Double(options_.reference_point[0]),
                                       ej::Double(options_.reference_point[1])}},
                  {"success", static_cast<int>(options_.success)}};
  j["generation"] = generation_;
  j["evaluations"] = evaluations_;
  nlohmann::json parents = nlohmann::json::array();
  for (const Individual& p : parents_) {
    parents.push_back({{"u", ej::Vector(p.u)},
                       {"f", {ej::Double(p.f[0]), ej::Double(p.f[1])}},
                       {"p_succ", ej::Double(p.p_succ)},
                       {"sigma", ej::Double(p.sigma)},
                       {"pc", ej::Vector(p.pc)},
                       {"C", ej::Matrix(p.c)}});
  }
  j["parents"] = parents;
  nlohmann::json told = nlohmann::json::array(), f = nlohmann::json::array();
  for (std::size_t k = 0; k < offspring_.size(); ++k) {
    told.push_back(told_[k] != 0);
    f.push_back({ej::Double(offspring_[k].f[0]), ej::Double(offspring_[k].f[1])});
  }
  j["told"] = told;
  j["f"] = f;
  nlohmann::json front = nlohmann::json::array();
  for (const Point2& p : archive_front_) front.push_back({ej::Double(p[0]), ej::Double(p[1])});
  j["archive_front"] = front;
  nlohmann::json hist = nlohmann::json::array();
  for (const MoGenerationRecord& r : history_)
    hist.push_back({{"generation", r.generation},
                    {"evaluations", r.evaluations},
                    {"population_hypervolume", ej::Double(r.population_hypervolume)},
                    {"archive_hypervolume", ej::Double(r.archive_hypervolume)},
                    {"archive_front_size", r.archive_front_size}});
  j["history"] = hist;
  return j.dump();
}

namespace {

Point2 ReadPoint2(const nlohmann::json& j, const std::string& field) {
  if (!j.is_array() || j.size() != 2) throw Error("mo_cmaes state: " + field + " must be a pair");
  return {ej::ReadDouble(j[0], field + "[0]"), ej::ReadDouble(j[1], field + "[1]")};
}

}  // namespace

MoCmaes MoCmaes::RestoreState(const std::string& text) {
  const nlohmann::json j = ej::Parse(text, "mo_cmaes state");
  if (!j.is_object() || !j.contains("format") || j["format"] != "gtos.mo_cmaes.v1")
    throw Error("mo_cmaes state: format is not gtos.mo_cmaes.v1; pass the text from MoCmaes::SaveState()");
  MoCmaes m;
  const nlohmann::json& o = ej::Field(j, "options", "mo_cmaes");
  m.options_.lower = ej::ReadDoubles(ej::Field(o, "lower", "options"), "options.lower");
  m.options_.upper = ej::ReadDoubles(ej::Field(o, "upper", "options"), "options.upper");
  m.options_.mu = static_cast<int>(ej::ReadInt(ej::Field(o, "mu", "options"), "options.mu"));
  m.options_.sigma0 = ej::ReadDouble(ej::Field(o, "sigma0", "options"), "options.sigma0");
  for (const auto& p : ej::Field(o, "initial_points", "options"))
    m.options_.initial_points.push_back(ej::ReadDoubles(p, "options.initial_points[]"));
  m.options_.seed = ej::ReadU64(ej::Field(o, "seed", "options"), "options.seed");
  m.options_.reference_point =
      ReadPoint2(ej::Field(o, "reference_point", "options"), "options.reference_point");
  const std::int64_t success = ej::ReadInt(ej::Field(o, "success", "options"), "options.success");
  if (success < 0 || success > 1) throw Error("mo_cmaes state: options.success must be 0 or 1");
  m.options_.success = static_cast<MoSuccess>(success);
  m.options_.Validate();
  m.InitDerived();
  const int mu = m.options_.mu, n = m.n_;
  m.generation_ = static_cast<int>(ej::ReadInt(ej::Field(j, "generation", "mo_cmaes"), "generation"));
  m.evaluations_ = ej::ReadInt(ej::Field(j, "evaluations", "mo_cmaes"), "evaluations");
  const nlohmann::json& parents = ej::Field(j, "parents", "mo_cmaes");
  if (!parents.is_array() || parents.size() != (m.generation_ == 0 ? 0u : static_cast<std::size_t>(mu)))
    throw Error("mo_cmaes state: parents must hold mu entries after generation 0; the state is corrupt");
  for (const auto& pj : parents) {
    Individual p;
    p.u = ej::ReadVector(ej::Field(pj, "u", "parents[]"), "parents[].u");
    p.f = ReadPoint2(ej::Field(pj, "f", "parents[]"), "parents[].f");
    p.p_succ = ej::ReadDouble(ej::Field(pj, "p_succ", "parents[]"), "parents[].p_succ");
    p.sigma = ej::ReadDouble(ej::Field(pj, "sigma", "parents[]"), "parents[].sigma");
    p.pc = ej::ReadVector(ej::Field(pj, "pc", "parents[]"), "parents[].pc");
    p.c = ej::ReadMatrix(ej::Field(pj, "C", "parents[]"), "parents[].C");
    if (p.u.size() != n || p.pc.size() != n || p.c.rows() != n || p.c.cols() != n)
      throw Error("mo_cmaes state: a parent's sizes do not match dimension " + std::to_string(n));
    p.step = Eigen::VectorXd::Zero(n);
    m.Factor(&p);
    m.parents_.push_back(std::move(p));
  }
  m.SampleGeneration();
  const nlohmann::json& told = ej::Field(j, "told", "mo_cmaes");
  const nlohmann::json& f = ej::Field(j, "f", "mo_cmaes");
  if (!told.is_array() || !f.is_array() || told.size() != static_cast<std::size_t>(mu) ||
      f.size() != static_cast<std::size_t>(mu))
    throw Error("mo_cmaes state: told/f must hold mu = " + std::to_string(mu) + " entries");
  for (int k = 0; k < mu; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    if (!told[kk].is_boolean()) throw Error("mo_cmaes state: told[" + std::to_string(k) + "] must be a bool");
    m.told_[kk] = told[kk].get<bool>() ? 1 : 0;
    m.offspring_[kk].f = ReadPoint2(f[kk], "f[" + std::to_string(k) + "]");
    if (m.told_[kk]) --m.pending_;
  }
  GTOS_CHECK(m.pending_ > 0, "a saved generation always has a result pending");
  for (const auto& p : ej::Field(j, "archive_front", "mo_cmaes"))
    m.archive_front_.push_back(ReadPoint2(p, "archive_front[]"));
  for (const auto& r : ej::Field(j, "history", "mo_cmaes")) {
    MoGenerationRecord rec;
    rec.generation = static_cast<int>(ej::ReadInt(ej::Field(r, "generation", "history[]"), "history[].generation"));
    rec.evaluations = ej::ReadInt(ej::Field(r, "evaluations", "history[]"), "history[].evaluations");
    rec.population_hypervolume = ej::ReadDouble(ej::Field(r, "population_hypervolume", "history[]"), "history[].population_hypervolume");
    rec.archive_hypervolume = ej::ReadDouble(ej::Field(r, "archive_hypervolume", "history[]"), "history[].archive_hypervolume");
    rec.archive_front_size = static_cast<int>(ej::ReadInt(ej::Field(r, "archive_front_size", "history[]"), "history[].archive_front_size"));
    m.history_.push_back(rec);
  }
  return m;
}

}  // namespace gtos::opt
