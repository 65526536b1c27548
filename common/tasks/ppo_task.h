// Task kind "single.ppo" (role "trainer", issue 15): PPO (common/rl) trained on the racing env of
// one track, for Table 1. The paper's settings (rl::PpoConfig::PaperRacing) with `steps` steps.
//   job spec   {"track": asset folder, "mode": "discrete" | "continuous", "steps", "seed",
//              "threads"}; assets: the track's files
//   payload    task index 0  →  result PpoResult (tag "PPO1": a JSON summary and the policy file)
// The policy is a deterministic function of the spec (results do not depend on the thread count,
// common/rl/README.md); the summary's wall time and steps/s are measurements, not results.
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "common/stages/single.h"

namespace gtos::tasks {

inline constexpr const char* kKindSinglePpo = stages::kSinglePpoKind;

struct PpoResult {
  nlohmann::json summary;  // steps, episodes, return of the last 20, wall_s, steps_per_s
  std::string policy;      // a .gtospol file's bytes (rl::EncodePolicy)
};

std::string EncodePpoResult(const PpoResult& r);
PpoResult DecodePpoResult(std::string_view bytes);  // checks the policy file too

}  // namespace gtos::tasks
