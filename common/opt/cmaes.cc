#include "common/opt/cmaes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "common/core/error.h"
#include "common/core/random.h"
#include "common/opt/exact_json.h"
#include "common/opt/linalg.h"

namespace gtos::opt {

namespace ej = exact_json;

CmaesParameters CmaesParameters::Defaults(int n, int lambda) {
  if (n < 1) throw Error("cmaes: dimension = " + std::to_string(n) + ", must be >= 1");
  if (lambda != 0 && lambda < 4)
    throw Error("cmaes.lambda = " + std::to_string(lambda) +
                ": must be >= 4 (or 0 for the default 4 + floor(3 ln n))");
  CmaesParameters p;
  const double nd = n;
  p.n = n;
  p.lambda = lambda > 0 ? lambda : 4 + static_cast<int>(std::floor(3.0 * std::log(nd)));
  p.mu = p.lambda / 2;
  p.weights.resize(p.mu);
  for (int i = 0; i < p.mu; ++i)
    p.weights[i] = std::log((p.lambda + 1) / 2.0) - std::log(static_cast<double>(i + 1));
  p.weights /= p.weights.sum();
  p.mueff = 1.0 / p.weights.squaredNorm();
  const double me = p.mueff;
  p.cc = (4.0 + me / nd) / (nd + 4.0 + 2.0 * me / nd);
  p.cs = (me + 2.0) / (nd + me + 5.0);
  p.c1 = 2.0 / ((nd + 1.3) * (nd + 1.3) + me);
  p.cmu = std::min(1.0 - p.c1, 2.0 * (0.25 + me + 1.0 / me - 2.0) / ((nd + 2.0) * (nd + 2.0) + me));
  p.damps = 1.0 + 2.0 * std::max(0.0, std::sqrt((me - 1.0) / (nd + 1.0)) - 1.0) + p.cs;
  p.chi_n = std::sqrt(nd) * (1.0 - 1.0 / (4.0 * nd) + 1.0 / (21.0 * nd * nd));
  return p;
}

void CmaesOptions::Validate() const {
  if (x0.empty()) throw Error("cmaes.x0: empty; give the initial mean (one value per coordinate)");
  for (std::size_t i = 0; i < x0.size(); ++i)
    if (!std::isfinite(x0[i]))
      throw Error("cmaes.x0[" + std::to_string(i) + "]: must be finite");
  if (!(sigma0 > 0.0) || !std::isfinite(sigma0))
    throw Error("cmaes.sigma0 = " + std::to_string(sigma0) + ": must be finite and > 0");
  if (lambda != 0 && lambda < 4)
    throw Error("cmaes.lambda = " + std::to_string(lambda) + ": must be >= 4, or 0 for the default");
  if (!lower.empty() || !upper.empty()) {
    if (lower.size() != x0.size() || upper.size() != x0.size())
      throw Error("cmaes.lower/upper: need " + std::to_string(x0.size()) +
                  " entries each (like x0), or both empty for no box");
    if (sigma0 > 1.0)
      throw Error("cmaes.sigma0 = " + std::to_string(sigma0) +
                  ": with a box sigma0 is in box widths and must be <= 1 (try 0.3)");
    BoxTransform(lower, upper).ToNormalized(
        Eigen::Map<const Eigen::VectorXd>(x0.data(), static_cast<Eigen::Index>(x0.size())),
        "cmaes.x0");
  }
  if (!(tol_x >= 0.0)) throw Error("cmaes.tol_x: must be >= 0");
  if (!(max_condition > 1.0)) throw Error("cmaes.max_condition: must be > 1");
}

Cmaes::Cmaes(const CmaesOptions& options) : options_(options) {
  options_.Validate();
  InitDerived();
  const int n = params_.n;
  const Eigen::Map<const Eigen::VectorXd> x0(options_.x0.data(), n);
  m_ = box_.empty() ? Eigen::VectorXd(x0) : box_[0].ToNormalized(x0, "cmaes.x0");
  sigma_ = options_.sigma0;
  pc_ = Eigen::VectorXd::Zero(n);
  ps_ = Eigen::VectorXd::Zero(n);
  c_ = Eigen::MatrixXd::Identity(n, n);
  b_ = Eigen::MatrixXd::Identity(n, n);
  d_ = Eigen::VectorXd::Ones(n);
  best_f_ = std::numeric_limits<double>::infinity();
  SampleGeneration();
}

void Cmaes::InitDerived() {
  params_ = CmaesParameters::Defaults(static_cast<int>(options_.x0.size()), options_.lambda);
  box_.clear();
  if (!options_.lower.empty()) box_.emplace_back(options_.lower, options_.upper);
}

void Cmaes::SampleGeneration() {
  const int n = params_.n, lam = params_.lambda;
  z_.resize(n, lam);
  Rng rng(DeriveSeed(options_.seed, static_cast<std::uint64_t>(generation_)));
  for (int k = 0; k < lam; ++k)
    for (int i = 0; i < n; ++i) z_(i, k) = rng.Normal();
  y_.noalias() = b_ * d_.asDiagonal() * z_;
  u_ = (sigma_ * y_).colwise() + m_;
  f_.assign(static_cast<std::size_t>(lam), 0.0);
  told_.assign(static_cast<std::size_t>(lam), 0);
  pending_ = lam;
}

bool Cmaes::told(int index) const {
  GTOS_CHECK(index >= 0 && index < params_.lambda, "index out of range");
  return told_[static_cast<std::size_t>(index)] != 0;
}

Eigen::VectorXd Cmaes::ToPhysical(const Eigen::VectorXd& u) const {
  return box_.empty() ? u : box_[0].ToPhysical(u);
}

Eigen::VectorXd Cmaes::Candidate(int index) const {
  Eigen::VectorXd x(params_.n);
  Candidate(index, std::span<double>(x.data(), static_cast<std::size_t>(x.size())));
  return x;
}

void Cmaes::Candidate(int index, std::span<double> x) const {
  if (index < 0 || index >= params_.lambda)
    throw Error("cmaes candidate index " + std::to_string(index) + ": must be in [0, " +
                std::to_string(params_.lambda) + ")");
  GTOS_CHECK(x.size() == static_cast<std::size_t>(params_.n), "output span has the wrong size");
  const double* u = u_.col(index).data();
  if (box_.empty()) {
    std::copy(u, u + params_.n, x.begin());
  } else {
    box_[0].ToPhysical(std::span<const double>(u, static_cast<std::size_t>(params_.n)), x);
  }
}

bool Cmaes::Tell(int generation, int index, double f) {
  if (generation != generation_)
    throw Error("cmaes tell: result for generation " + std::to_string(generation) +
                " but generation " + std::to_string(generation_) +
                " is being evaluated; drop stale results");
  if (index < 0 || index >= params_.lambda)
    throw Error("cmaes tell: index " + std::to_string(index) + " outside [0, " +
                std::to_string(params_.lambda) + ")");
  if (std::isnan(f))
    throw Error("cmaes tell: f = NaN for index " + std::to_string(index) +
                "; report a failed evaluation as +inf or a finite penalty");
  const auto k = static_cast<std::size_t>(index);
  if (told_[k])
    throw Error("cmaes tell: index " + std::to_string(index) + " of generation " +
                std::to_string(generation) + " was already told; tell each result once");
  told_[k] = 1;
  f_[k] = f;
  if (--pending_ > 0) return false;
  Update();
  return true;
}

void Cmaes::TellAll(std::span<const double> f) {
  if (f.size() != static_cast<std::size_t>(params_.lambda))
    throw Error("cmaes TellAll: " + std::to_string(f.size()) + " results for lambda = " +
                std::to_string(params_.lambda));
  const int g = generation_;
  for (int i = 0; i < params_.lambda; ++i) Tell(g, i, f[static_cast<std::size_t>(i)]);
}

void Cmaes::Update() {
  const CmaesParameters& p = params_;
  const int n = p.n, lam = p.lambda, mu = p.mu;

  // Rank by (f, index): independent of the order in which results arrived.
  std::vector<int> order(static_cast<std::size_t>(lam));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const double fa = f_[static_cast<std::size_t>(a)], fb = f_[static_cast<std::size_t>(b)];
    return fa != fb ? fa < fb : a < b;
  });
  const int best = order[0];
  if (f_[static_cast<std::size_t>(best)] < best_f_ || best_u_.size() == 0) {
    best_f_ = f_[static_cast<std::size_t>(best)];
    best_u_ = u_.col(best);
  }

  // Recombination: y_w = Σ w_i y_{i:λ}, z_w likewise (C^{-1/2} y_w = B z_w).
  Eigen::VectorXd yw = Eigen::VectorXd::Zero(n), zw = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < mu; ++i) {
    yw += p.weights[i] * y_.col(order[static_cast<std::size_t>(i)]);
    zw += p.weights[i] * z_.col(order[static_cast<std::size_t>(i)]);
  }
  m_ += sigma_ * yw;  // c_m = 1

  // Cumulation for σ, then the h_σ stall of p_c (tutorial eq. for h_σ, with g + 1 generations).
  ps_ = (1.0 - p.cs) * ps_ + std::sqrt(p.cs * (2.0 - p.cs) * p.mueff) * (b_ * zw);
  const double ps_norm = ps_.norm();
  const double denom = std::sqrt(1.0 - std::pow(1.0 - p.cs, 2.0 * (generation_ + 1)));
  const bool hsig = ps_norm / denom < (1.4 + 2.0 / (n + 1.0)) * p.chi_n;
  pc_ = (1.0 - p.cc) * pc_;
  if (hsig) pc_ += std::sqrt(p.cc * (2.0 - p.cc) * p.mueff) * yw;

  // Covariance: rank-one + rank-μ, δ(h_σ) = (1 − h_σ) c_c (2 − c_c).
  const double delta_h = hsig ? 0.0 : p.cc * (2.0 - p.cc);
  Eigen::MatrixXd rank_mu = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < mu; ++i) {
    const auto col = y_.col(order[static_cast<std::size_t>(i)]);
    rank_mu.noalias() += p.weights[i] * (col * col.transpose());
  }
  c_ = (1.0 + p.c1 * delta_h - p.c1 - p.cmu) * c_ + p.c1 * (pc_ * pc_.transpose()) +
       p.cmu * rank_mu;
  for (int col = 0; col < n; ++col)  // exact symmetry: mirror the upper triangle
    for (int row = col + 1; row < n; ++row) c_(row, col) = c_(col, row);

  sigma_ *= std::exp((p.cs / p.damps) * (ps_norm / p.chi_n - 1.0));
  if (!box_.empty()) {
    // The folded objective is periodic (period 2) in every u_i, so moving the mean by a multiple
    // of 2 is an exact symmetry: keep it in [-1, 1) so it cannot drift off. A step size above the
    // box width (u-units of 1) only samples the periodic copies at random and would grow without
    // bound, so cap σ·max √C_ii at 1.
    for (int i = 0; i < n; ++i) m_[i] -= 2.0 * std::floor(0.5 * (m_[i] + 1.0));
    const double widest = sigma_ * std::sqrt(MaxOf(c_.diagonal()));
    if (widest > 1.0) sigma_ /= widest;
  }

  evaluations_ += lam;
  ++generation_;
  if (static_cast<double>(evaluations_ - eigen_evaluations_) > lam / ((p.c1 + p.cmu) * n * 10.0))
    Decompose();

  const double max_sd = std::sqrt(MaxOf(c_.diagonal()));
  if (sigma_ * max_sd < options_.tol_x) {
    stop_ = CmaesStop::kTolX;
  } else if (MaxOf(d_) * MaxOf(d_) > options_.max_condition * MinOf(d_) * MinOf(d_)) {
    stop_ = CmaesStop::kConditionCov;
  } else {
    stop_ = CmaesStop::kNone;
  }
  SampleGeneration();
}

void Cmaes::Decompose() {
  eigen_evaluations_ = evaluations_;
  Eigen::VectorXd values;
  SymmetricEigen(c_, &values, &b_);
  // Rounding can make a tiny eigenvalue negative; keep D real and positive (a blow-up would show
  // in the condition stop).
  const double floor_value = std::max(MaxOf(values), 1e-300) * 1e-20;
  for (Eigen::Index i = 0; i < values.size(); ++i) values[i] = std::max(values[i], floor_value);
  d_ = values.cwiseSqrt();
}

Eigen::VectorXd Cmaes::mean() const { return ToPhysical(m_); }

Eigen::VectorXd Cmaes::best_x() const {
  return best_u_.size() == 0 ? Eigen::VectorXd() : ToPhysical(best_u_);
}

std::string Cmaes::SaveState() const {
  nlohmann::json j;
  j["format"] = "gtos.cmaes.v1";
  j["options"] = {{"x0", ej::Doubles(options_.x0)},
                  {"sigma0", ej::Double(options_.sigma0)},
                  {"lambda", options_.lambda},
                  {"seed", ej::U64(options_.seed)},
                  {"lower", ej::Doubles(options_.lower)},
                  {"upper", ej::Doubles(options_.upper)},
                  {"tol_x", ej::Double(options_.tol_x)},
                  {"max_condition", ej::Double(options_.max_condition)}};
  j["mean"] = ej::Vector(m_);
  j["sigma"] = ej::Double(sigma_);
  j["pc"] = ej::Vector(pc_);
  j["ps"] = ej::Vector(ps_);
  j["C"] = ej::Matrix(c_);
  j["B"] = ej::Matrix(b_);
  j["D"] = ej::Vector(d_);
  j["generation"] = generation_;
  j["evaluations"] = evaluations_;
  j["eigen_evaluations"] = eigen_evaluations_;
  j["stop"] = static_cast<int>(stop_);
  j["best_f"] = ej::Double(best_f_);
  j["best_u"] = ej::Vector(best_u_);
  nlohmann::json told = nlohmann::json::array(), f = nlohmann::json::array();
  for (std::size_t k = 0; k < told_.size(); ++k) {
    told.push_back(told_[k] != 0);
    f.push_back(ej::Double(f_[k]));
  }
  j["told"] = told;
  j["f"] = f;
  return j.dump();
}

Cmaes Cmaes::RestoreState(const std::string& text) {
  const nlohmann::json j = ej::Parse(text, "cmaes state");
  if (!j.is_object() || !j.contains("format") || j["format"] != "gtos.cmaes.v1")
    throw Error("cmaes state: format is not gtos.cmaes.v1; pass the text from Cmaes::SaveState()");
  Cmaes c;
  const nlohmann::json& o = ej::Field(j, "options", "cmaes");
  c.options_.x0 = ej::ReadDoubles(ej::Field(o, "x0", "options"), "options.x0");
  c.options_.sigma0 = ej::ReadDouble(ej::Field(o, "sigma0", "options"), "options.sigma0");
  c.options_.lambda = static_cast<int>(ej::ReadInt(ej::Field(o, "lambda", "options"), "options.lambda"));
  c.options_.seed = ej::ReadU64(ej::Field(o, "seed", "options"), "options.seed");
  c.options_.lower = ej::ReadDoubles(ej::Field(o, "lower", "options"), "options.lower");
  c.options_.upper = ej::ReadDoubles(ej::Field(o, "upper", "options"), "options.upper");
  c.options_.tol_x = ej::ReadDouble(ej::Field(o, "tol_x", "options"), "options.tol_x");
  c.options_.max_condition =
      ej::ReadDouble(ej::Field(o, "max_condition", "options"), "options.max_condition");
  c.options_.Validate();
  c.InitDerived();
  const int n = c.params_.n, lam = c.params_.lambda;
  c.m_ = ej::ReadVector(ej::Field(j, "mean", "cmaes"), "mean");
  c.sigma_ = ej::ReadDouble(ej::Field(j, "sigma", "cmaes"), "sigma");
  c.pc_ = ej::ReadVector(ej::Field(j, "pc", "cmaes"), "pc");
  c.ps_ = ej::ReadVector(ej::Field(j, "ps", "cmaes"), "ps");
  c.c_ = ej::ReadMatrix(ej::Field(j, "C", "cmaes"), "C");
  c.b_ = ej::ReadMatrix(ej::Field(j, "B", "cmaes"), "B");
  c.d_ = ej::ReadVector(ej::Field(j, "D", "cmaes"), "D");
  c.generation_ = static_cast<int>(ej::ReadInt(ej::Field(j, "generation", "cmaes"), "generation"));
  c.evaluations_ = ej::ReadInt(ej::Field(j, "evaluations", "cmaes"), "evaluations");
  c.eigen_evaluations_ = ej::ReadInt(ej::Field(j, "eigen_evaluations", "cmaes"), "eigen_evaluations");
  const std::int64_t stop = ej::ReadInt(ej::Field(j, "stop", "cmaes"), "stop");
  c.best_f_ = ej::ReadDouble(ej::Field(j, "best_f", "cmaes"), "best_f");
  c.best_u_ = ej::ReadVector(ej::Field(j, "best_u", "cmaes"), "best_u");
  if (c.m_.size() != n || c.pc_.size() != n || c.ps_.size() != n || c.d_.size() != n ||
      c.c_.rows() != n || c.c_.cols() != n || c.b_.rows() != n || c.b_.cols() != n ||
      (c.best_u_.size() != 0 && c.best_u_.size() != n) || stop < 0 || stop > 2 ||
      c.generation_ < 0)
    throw Error("cmaes state: sizes do not match dimension " + std::to_string(n) +
                "; the state is corrupt");
  c.stop_ = static_cast<CmaesStop>(stop);
  c.SampleGeneration();  // the same draws: Rng(DeriveSeed(seed, generation)) and the same B, D
  const nlohmann::json& told = ej::Field(j, "told", "cmaes");
  const nlohmann::json& f = ej::Field(j, "f", "cmaes");
  if (!told.is_array() || !f.is_array() || told.size() != static_cast<std::size_t>(lam) ||
      f.size() != static_cast<std::size_t>(lam))
    throw Error("cmaes state: told/f must hold lambda = " + std::to_string(lam) + " entries");
  for (int k = 0; k < lam; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    if (!told[kk].is_boolean()) throw Error("cmaes state: told[" + std::to_string(k) + "] must be a bool");
    c.told_[kk] = told[kk].get<bool>() ? 1 : 0;
    c.f_[kk] = ej::ReadDouble(f[kk], "f[" + std::to_string(k) + "]");
    if (c.told_[kk]) --c.pending_;
  }
  GTOS_CHECK(c.pending_ > 0, "a saved generation always has a result pending");
  return c;
}

}  // namespace gtos::opt
