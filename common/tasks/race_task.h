// Task kind "race.h2h" (the head-to-head experiment, DESIGN §2, Table 2): one start = the
// game-theoretic ego's race and the non-GT ego's race from one snapshot (LiDAR seeds included),
// against the same opponent.
//   job spec   {"config", "track_dir", "population", "model"}: the canonical YAML and asset names
//   payload    start index (jobs::EncodeTaskIndex)  →  result RaceOutcome (tag "RCE1")
//
// Starts: for each opponent kind in race.opponents (non_gt: the P_DPP2 points, random: as many
// θ's drawn from P_all, one per opponent variant, unseen: as many pure-pursuit drivers of the
// demo's line — a planner of another kind, blind to the ego — at speed scales 0.8..1.0), every
// (ego variant i ∈ P_DPP1, opponent j) pairing × race.sides × race.lines starts. Start line L:
// an arc length drawn from Rng(DeriveSeed(StageSeed(run.seed, race), L)), the same for every
// pairing; side 0: the ego starts enumerate.gap_m behind, side 1: ahead.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "common/config/run_config.h"
#include "common/control/pure_pursuit.h"
#include "common/game/objective_game.h"
#include "common/jobs/job.h"
#include "common/nn/model_file.h"
#include "common/objective/online_racer.h"
#include "common/objective/population_file.h"
#include "common/objective/race_world.h"

namespace gtos::tasks {

inline constexpr const char* kKindRace = "race.h2h";

struct RaceStart {
  int kind;  // index into the opponent kinds
  int ego;   // index into P_DPP1
  int opp;   // opponent variant index
  int side;  // 0: ego behind, 1: ego ahead
  int line;  // start line
};

// The stage's constant model, built the same way by the coordinator and by every worker.
struct RaceModel {
  RaceModel(const config::RunConfig& config, const std::filesystem::path& population_csv,
            const std::filesystem::path& track_dir, const std::filesystem::path& lut_path,
            const std::filesystem::path& model_path);
  RaceModel(const RaceModel&) = delete;
  RaceModel& operator=(const RaceModel&) = delete;

  game::ObjectivePoint V(int id) const { return {{pop.archive[id].v[0], pop.archive[id].v[1], 0, 0}}; }
  const std::string& Kind(const RaceStart& t) const { return kinds[static_cast<std::size_t>(t.kind)]; }
  // The opponent's population id; -1 for an unseen one (not in the population).
  int OpponentId(const RaceStart& t) const;
  const PurePursuit* OpponentPursuit(const RaceStart& t) const;
  AgentParams Theta(int id) const;

  game::ObjectiveGameConfig g;
  std::vector<std::string> kinds;
  objective::Population pop;
  objective::RaceWorld world;
  RaceLine unseen_line;  // what the unseen opponents follow
  nn::MlpModel model;
  std::uint64_t seed;
  double gap_m, start_speed;
  objective::OnlineRaceConfig online;
  std::vector<double> line_s;
  std::vector<int> random_opp;
  std::vector<PurePursuit> unseen;
  std::vector<RaceStart> starts;
};

// Both races of one start.
struct RaceOutcome {
  objective::OnlineRaceResult gt, non_gt;
};
std::string EncodeRaceOutcome(const RaceOutcome& o);
RaceOutcome DecodeRaceOutcome(std::string_view bytes);

// The race job "<run_id>/<stage>/0": track, population.csv and the model as assets.
jobs::JobSpec RaceJob(const config::RunConfig& config, const std::string& run_id, const std::string& stage,
                      const std::filesystem::path& track_dir, const std::filesystem::path& population_csv,
                      const std::filesystem::path& model_path);

// One start of the race stage replayed exactly (same model, start and seeds), with the poses
// every `record_every` steps; `gt_observer` (may be empty) sees every step of the GT ego's race
// (for a video). `start` is the row of race/games.csv (0-based). The GT race's gap equals the
// stage's (tested).
struct RaceReplay {
  int start = 0;
  std::string opponent_kind;
  int ego_id = 0, opp_id = 0;  // population ids
  int side = 0, line = 0;
  double start_s = 0.0;
  std::filesystem::path track_dir;
  objective::OnlineRaceResult gt, non_gt;
};
RaceReplay ReplayRaceStart(const config::RunConfig& config, const std::filesystem::path& population_csv,
                           const std::filesystem::path& track_dir, const std::filesystem::path& lut_path,
                           const std::filesystem::path& model_path, int start, int record_every,
                           const StepObserver& gt_observer = {});

void RegisterRaceTask();

}  // namespace gtos::tasks
