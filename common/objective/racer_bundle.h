// A racer bundle: everything an online game-theoretic racer needs, in one versioned, checksummed
// file (written by the train task next to the regret model, published on the model topic by the
// trainer, pulled and raced by `gtos race --ego-racer`):
//   the regret MLP (the model file's bytes, itself checksummed), the population F⁻¹ inverts over
//   (θ and raw V of P_all, the P_pf and P_no ids), the Objective Space's units, inverse set and
//   scales, the game's shape (m, k, ε, T), the feature layout (names and hash), the race's
//   settings (decisions, LiDAR rate, τ_max, the population's segment length) and the run id.
//
// Layout (little endian):
//   "GTOSRACR" (8) | format version u32 | header length u64 | header (JSON text; doubles as hex
//   floats, so every θ and V comes back bit for bit) | model length u64 | model file bytes |
//   SHA-256 (64 lowercase hex characters) of everything before it.
// Loading checks size, magic, version, lengths, the checksum, the header's fields, the model file
// (its own checks) and that the model's input width and layout hash are the header's; every
// failure is a one-line gtos::Error naming the file.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "common/game/features.h"
#include "common/game/objective_game.h"
#include "common/nn/model_file.h"
#include "common/objective/online_racer.h"
#include "common/objective/population_file.h"
#include "common/objective/space.h"

namespace gtos::objective {

inline constexpr char kRacerMagic[8] = {'G', 'T', 'O', 'S', 'R', 'A', 'C', 'R'};
inline constexpr unsigned kRacerFormatVersion = 1;

struct RacerBundle {
  std::string run_id;
  Population population;        // P_all with P_pf and P_no ids (the DPP ids are not carried)
  SpaceSpec space;
  OnlineRaceConfig race;        // game shape, features, decisions, population segment, rollout rates
  std::string model_file;       // the regret model's file bytes (common/nn/model_file.h)

  bool operator==(const RacerBundle& o) const;
};

std::string EncodeRacerBundle(const RacerBundle& bundle);
RacerBundle DecodeRacerBundle(std::string_view bytes, const std::string& where);
// Atomic write; returns the file's SHA-256.
std::string SaveRacerBundle(const std::filesystem::path& path, const RacerBundle& bundle);
RacerBundle LoadRacerBundle(const std::filesystem::path& path);

// A loaded racer: its population, space and model, ready for an OnlineRacer (GtPolicy).
class Racer {
 public:
  explicit Racer(RacerBundle bundle);
  Racer(const Racer&) = delete;
  Racer& operator=(const Racer&) = delete;
  const RacerBundle& bundle() const { return bundle_; }
  const ObjectiveSpace& space() const { return space_; }
  GtPolicy policy() { return GtPolicy{&space_, &predictor_}; }
  // A start V: the normalized V of P_pf point `index` (mod |P_pf|): the paper's agent starts at a
  // Pareto point.
  game::ObjectivePoint ParetoStart(int index) const;

 private:
  RacerBundle bundle_;
  ObjectiveSpace space_;
  nn::MlpModel model_;
  nn::Predictor predictor_;
};

}  // namespace gtos::objective
