// The Objective Space as every stage and racer uses it
// (docs/choices.md#the-units-of-the-objective-space): V = (f_agg, f_res) measured in normalized
// units, each basis function divided by a
// per-axis scale fixed once per run. Every distance and step is in these units: d_near, the DPP
// kernel, F⁻¹, the opponent's location, the action step ε, the exploration bonus and the regret
// features. Raw units (scale 1 on both axes) stay available for comparison.
//
// The scale: the sample standard deviation, over the genomes of generation 0, of each genome's
// raw V (the mean over its scenarios of the measured f_agg and f_res, before the exploration
// bonus). Generation 0 is the MO-CMA-ES's initial sample around the centre of the policy box,
// drawn before any selection: its spread says how far the basis functions move across policies,
// not where the optimizer converged; it is known before generation 0 is scored (so the bonus
// and the optimizer's objectives of every generation use one scale) and is a deterministic
// function of the run seed.
//
// F⁻¹ inverts over the near-optimal set P_no by default, as the paper does ("we use a
// near-optimal set based on the Pareto front"); over all of P_all as an option. The opponent is
// located over the same set: its V is that of the inverse set's point nearest to its measured V.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "common/game/objective_game.h"
#include "common/objective/population_file.h"
#include "common/opt/archive.h"
#include "common/planner/agent.h"

namespace gtos::objective {

enum class Units { kNormalized, kRaw };
enum class InverseOver { kNearOptimal, kAll };
const char* UnitsName(Units u);             // "normalized" | "raw"
const char* InverseOverName(InverseOver o);  // "p_no" | "p_all"

// V_normalized = V_raw / scale, per axis (f_agg metres, f_res seconds).
struct ObjectiveScale {
  double agg = 1.0, res = 1.0;
  bool operator==(const ObjectiveScale&) const = default;
};

// The sample standard deviation (n − 1) of each axis of raw V's. Throws gtos::Error when there
// are fewer than 2 points or an axis has no spread (its distances would mean nothing).
ObjectiveScale SpreadScale(std::span<const opt::Point2> raw);

// The run's choice, as stages, models and racer bundles record it.
struct SpaceSpec {
  Units units = Units::kNormalized;
  InverseOver inverse_over = InverseOver::kNearOptimal;
  ObjectiveScale scale;  // (1, 1) in raw units
  bool operator==(const SpaceSpec&) const = default;
};

// objective_space.json, next to population.csv: the units, the inverse set, the scale (exact hex
// floats, and decimals to read) and how it was measured. Atomic write; the reader throws
// gtos::Error naming the file and the field.
void WriteSpaceSpec(const std::filesystem::path& path, const SpaceSpec& spec);
SpaceSpec ReadSpaceSpec(const std::filesystem::path& path);
// The spec a run config asks for, with the scale of its objective_space.json (`path`): the
// file's units and inverse set must be the config's (else the run directory is of another config).
Units ParseUnits(const std::string& name, const std::string& where);
InverseOver ParseInverseOver(const std::string& name, const std::string& where);

// The planner parameters of a population record.
AgentParams ThetaOf(const opt::GenomeRecord& record);

class ObjectiveSpace {
 public:
  // `population` must outlive this. Throws gtos::Error when the inverse set is empty or a scale
  // is not finite and > 0.
  ObjectiveSpace(const Population* population, const SpaceSpec& spec);

  const SpaceSpec& spec() const { return spec_; }
  const Population& population() const { return *population_; }
  game::ObjectivePoint Normalize(double f_agg_raw, double f_res_raw) const;
  // The normalized V of population point `id`.
  game::ObjectivePoint V(int id) const;
  // The inverse set (ids, ascending): P_no or P_all.
  const std::vector<int>& inverse_ids() const { return inverse_ids_; }
  // The inverse set's point nearest to v (Euclidean in normalized V; ties: the lowest id).
  int Nearest(const game::ObjectivePoint& v) const;
  // F⁻¹(v): the θ of Nearest(v).
  AgentParams InverseMap(const game::ObjectivePoint& v) const;
  // Where a measured car sits: the normalized V of the inverse set's point nearest to its raw
  // (f_agg, f_res).
  game::ObjectivePoint Locate(double f_agg_raw, double f_res_raw) const;

 private:
  const Population* population_;
  SpaceSpec spec_;
  std::vector<int> inverse_ids_;
  std::vector<double> x_, y_;  // normalized V of the inverse set, in inverse_ids_ order
};

}  // namespace gtos::objective
