// Task kind "enumerate.subtree" (game-tree enumeration, DESIGN §1): for every pair
// (V_ego ∈ P_DPP1, V_opp ∈ P_DPP2) of the run's population, every joint action sequence of the
// m-segment game, played on the racing simulator with prefix sharing. A task is one subtree
// below a first joint action (J = 4k² tasks per tree): task t = tree t / J, first joint t % J.
//   job spec   {"config": canonical YAML, "track_dir": asset folder, "population": asset name}
//   payload    task index (jobs::EncodeTaskIndex)  →  result game::SubtreeResult (tag "SBT1")
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "common/config/run_config.h"
#include "common/game/objective_game.h"
#include "common/jobs/job.h"
#include "common/objective/population_file.h"
#include "common/objective/race_world.h"

namespace gtos::tasks {

inline constexpr const char* kKindEnumerate = "enumerate.subtree";

// The game of the enumerate section (k = 2 basis functions); validated.
game::ObjectiveGameConfig GameConfigOf(const config::EnumerateSection& e);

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
                   const std::filesystem::path& track_dir, const std::filesystem::path& lut_path);
  EnumerationModel(const EnumerationModel&) = delete;
  EnumerationModel& operator=(const EnumerationModel&) = delete;
  game::ObjectivePoint V(int id) const { return {{pop.archive[id].v[0], pop.archive[id].v[1], 0, 0}}; }
  int num_tasks() const { return static_cast<int>(pairs.size()) * g.num_joint_actions(); }

  game::ObjectiveGameConfig g;
  objective::Population pop;
  objective::RaceWorld world;
  RolloutConfig rollout;
  std::vector<TreePair> pairs;
};

// The enumeration job "<run_id>/enumerate/0" over the track and population.csv.
jobs::JobSpec EnumerateJob(const config::RunConfig& config, const std::string& run_id,
                           const std::filesystem::path& track_dir, const std::filesystem::path& population_csv);

std::string EncodeSubtreeResult(const game::SubtreeResult& r);
game::SubtreeResult DecodeSubtreeResult(std::string_view bytes);

void RegisterEnumerateTask();

}  // namespace gtos::tasks
