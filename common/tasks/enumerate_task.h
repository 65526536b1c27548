// Task kind "enumerate.subtree" (game-tree enumeration, docs/method.md#enumeration-and-cfr): for
// every pair
// (V_ego ∈ P_DPP1, V_opp ∈ P_DPP2) of the run's population, every joint action sequence of the
// m-segment game, played on the racing simulator with prefix sharing. A task is one subtree
// below a first joint action (J = 4k² tasks per tree): task t = tree t / J, first joint t % J.
//   job spec   {"config": canonical YAML, "track_dir": asset folder, "population": asset name,
//               "space": asset name of objective_space.json}
//   payload    task index (jobs::EncodeTaskIndex)  →  result game::SubtreeResult (tag "SBT1")
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "common/config/run_config.h"
#include "common/game/objective_game.h"
#include "common/jobs/job.h"
#include "common/game/features.h"
#include "common/objective/population_file.h"
#include "common/objective/race_world.h"
#include "common/objective/space.h"
#include "common/stages/enumerate.h"

namespace gtos::tasks {

inline constexpr const char* kKindEnumerate = stages::kEnumerateKind;

// The game of the enumerate section (k = 2 basis functions); validated.
game::ObjectiveGameConfig GameConfigOf(const stages::EnumerateSection& e);
game::FeatureKind FeatureKindOf(const stages::EnumerateSection& e);

// The run's Objective Space: the objective section's units and inverse set with the scale the
// synthesize stage measured (objective_space.json next to population.csv). Throws gtos::Error
// when the file is missing or records other units or another inverse set than the config.
objective::SpaceSpec SpaceSpecOf(const config::RunConfig& config, const std::filesystem::path& space_json);
// objective_space.json next to a population.csv.
std::filesystem::path SpaceFileOf(const std::filesystem::path& population_csv);

// One tree: the two population points and where the cars start.
struct TreePair {
  int ego, opp;             // population ids
  CarStart start[2];
  std::uint64_t seed;       // the world's seed
  double start_s[2];        // arc lengths of the starts on the planner line (m)
};

// The stage's constant model, built the same way by the coordinator and by every worker of an
// enumerate job: the game, the population, the race world, the pairs and their starts (pair p
// from Rng(DeriveSeed(StageSeed(run seed, enumerate), p))).
struct EnumerationModel {
  EnumerationModel(const config::RunConfig& config, const std::filesystem::path& population_csv,
                   const std::filesystem::path& space_json, const std::filesystem::path& track_dir,
                   const std::filesystem::path& lut_path);
  EnumerationModel(const EnumerationModel&) = delete;
  EnumerationModel& operator=(const EnumerationModel&) = delete;
  game::ObjectivePoint V(int id) const { return space.V(id); }
  int num_tasks() const { return static_cast<int>(pairs.size()) * g.num_joint_actions(); }

  game::ObjectiveGameConfig g;
  objective::Population pop;
  objective::ObjectiveSpace space;
  objective::RaceWorld world;
  RolloutConfig rollout;
  std::vector<TreePair> pairs;
};

// The enumeration job "<run_id>/enumerate/0" over the track, population.csv and
// objective_space.json.
jobs::JobSpec EnumerateJob(const config::RunConfig& config, const std::string& run_id,
                           const std::filesystem::path& track_dir, const std::filesystem::path& population_csv);

std::string EncodeSubtreeResult(const game::SubtreeResult& r);
game::SubtreeResult DecodeSubtreeResult(std::string_view bytes);

}  // namespace gtos::tasks
