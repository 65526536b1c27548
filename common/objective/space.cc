#include "common/objective/space.h"

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "common/core/csv.h"
#include "common/core/error.h"
#include "common/io/atomic_file.h"
#include "common/opt/exact_json.h"

namespace gtos::objective {

const char* UnitsName(Units u) { return u == Units::kRaw ? "raw" : "normalized"; }
const char* InverseOverName(InverseOver o) { return o == InverseOver::kAll ? "p_all" : "p_no"; }

Units ParseUnits(const std::string& name, const std::string& where) {
  if (name == "normalized") return Units::kNormalized;
  if (name == "raw") return Units::kRaw;
  throw Error(where + ": units '" + name + "': expected normalized or raw");
}

InverseOver ParseInverseOver(const std::string& name, const std::string& where) {
  if (name == "p_no") return InverseOver::kNearOptimal;
  if (name == "p_all") return InverseOver::kAll;
  throw Error(where + ": inverse_over '" + name + "': expected p_no or p_all");
}

void WriteSpaceSpec(const std::filesystem::path& path, const SpaceSpec& spec) {
  namespace ej = opt::exact_json;
  const nlohmann::json j = {
      {"units", UnitsName(spec.units)},
      {"inverse_over", InverseOverName(spec.inverse_over)},
      {"scale", {{"f_agg_m", ej::Double(spec.scale.agg)}, {"f_res_s", ej::Double(spec.scale.res)}}},
      {"scale_decimal", {{"f_agg_m", spec.scale.agg}, {"f_res_s", spec.scale.res}}},
      {"v", "V = (f_agg / scale.f_agg_m, f_res / scale.f_res_s)"},
      {"statistic", spec.units == Units::kRaw
                        ? "none: raw units (metres, seconds)"
                        : "sample standard deviation over generation 0's genomes of their raw V (the mean over "
                          "scenarios of the measured f_agg and f_res, before the exploration bonus)"}};
  io::WriteJsonAtomic(path, j);
}

SpaceSpec ReadSpaceSpec(const std::filesystem::path& path) {
  namespace ej = opt::exact_json;
  const std::string where = path.string();
  const nlohmann::json j = ej::Parse(ReadFileText(path), where);
  if (!j.is_object()) throw Error(where + ": expected a JSON object (objective_space.json)");
  SpaceSpec s;
  const nlohmann::json& units = ej::Field(j, "units", where);
  const nlohmann::json& over = ej::Field(j, "inverse_over", where);
  if (!units.is_string() || !over.is_string()) throw Error(where + ": units and inverse_over must be strings");
  s.units = ParseUnits(units.get<std::string>(), where);
  s.inverse_over = ParseInverseOver(over.get<std::string>(), where);
  const nlohmann::json& scale = ej::Field(j, "scale", where);
  s.scale.agg = ej::ReadDouble(ej::Field(scale, "f_agg_m", where), where + ": scale.f_agg_m");
  s.scale.res = ej::ReadDouble(ej::Field(scale, "f_res_s", where), where + ": scale.f_res_s");
  for (const double x : {s.scale.agg, s.scale.res}) {
    if (!(x > 0.0) || !std::isfinite(x)) throw Error(where + ": scale: per-axis scales must be finite and > 0");
  }
  return s;
}

AgentParams ThetaOf(const opt::GenomeRecord& record) {
  AgentParams a;
  for (int i = 0; i < AgentParams::kDim; ++i) a.theta[i] = record.theta[static_cast<std::size_t>(i)];
  return a;
}

ObjectiveScale SpreadScale(std::span<const opt::Point2> raw) {
  if (raw.size() < 2) throw Error("objective scale: needs at least 2 genomes, got " + std::to_string(raw.size()));
  double scale[2];
  for (int a = 0; a < 2; ++a) {
    double mean = 0.0;
    for (const opt::Point2& p : raw) mean += p[static_cast<std::size_t>(a)];
    mean /= static_cast<double>(raw.size());
    double ss = 0.0;
    for (const opt::Point2& p : raw) {
      const double d = p[static_cast<std::size_t>(a)] - mean;
      ss += d * d;
    }
    scale[a] = std::sqrt(ss / static_cast<double>(raw.size() - 1));
    if (!(scale[a] > 0.0) || !std::isfinite(scale[a])) {
      throw Error(std::string("objective scale: ") + (a == 0 ? "f_agg" : "f_res") +
                  " has no spread over generation 0 (every genome measured the same); raise "
                  "synthesize.population or synthesize.scenarios, or use objective.units: raw");
    }
  }
  return {scale[0], scale[1]};
}

ObjectiveSpace::ObjectiveSpace(const Population* population, const SpaceSpec& spec)
    : population_(population), spec_(spec) {
  GTOS_CHECK(population_ != nullptr, "objective space: a population is required");
  for (const double s : {spec_.scale.agg, spec_.scale.res}) {
    if (!(s > 0.0) || !std::isfinite(s)) throw Error("objective space: scales must be finite and > 0");
  }
  if (spec_.inverse_over == InverseOver::kNearOptimal) {
    inverse_ids_ = population_->near_optimal;
  } else {
    for (int id = 0; id < population_->archive.size(); ++id) inverse_ids_.push_back(id);
  }
  if (inverse_ids_.empty()) {
    throw Error(std::string("objective space: the inverse set ") + InverseOverName(spec_.inverse_over) +
                " is empty (run the synthesize stage first)");
  }
  for (int id : inverse_ids_) {
    const game::ObjectivePoint v = V(id);
    x_.push_back(v.v[0]);
    y_.push_back(v.v[1]);
  }
}

game::ObjectivePoint ObjectiveSpace::Normalize(double f_agg_raw, double f_res_raw) const {
  game::ObjectivePoint v;
  v.v[0] = f_agg_raw / spec_.scale.agg;
  v.v[1] = f_res_raw / spec_.scale.res;
  return v;
}

game::ObjectivePoint ObjectiveSpace::V(int id) const {
  const opt::Point2& raw = population_->archive[id].v;
  return Normalize(raw[0], raw[1]);
}

int ObjectiveSpace::Nearest(const game::ObjectivePoint& v) const {
  std::size_t best = 0;
  double best_d = 0.0;
  for (std::size_t i = 0; i < inverse_ids_.size(); ++i) {
    const double dx = x_[i] - v.v[0], dy = y_[i] - v.v[1];
    const double d = dx * dx + dy * dy;
    if (i == 0 || d < best_d) {  // ids ascend: the first of equal distances is the lowest id
      best_d = d;
      best = i;
    }
  }
  return inverse_ids_[best];
}

AgentParams ObjectiveSpace::InverseMap(const game::ObjectivePoint& v) const {
  return ThetaOf(population_->archive[Nearest(v)]);
}

game::ObjectivePoint ObjectiveSpace::Locate(double f_agg_raw, double f_res_raw) const {
  return V(Nearest(Normalize(f_agg_raw, f_res_raw)));
}

}  // namespace gtos::objective
