// Task kind "race.h2h" (the head-to-head experiment, docs/method.md#the-experiments, Table 2): one
// start = the
// game-theoretic ego's race and the non-GT ego's race from one snapshot (LiDAR seeds included),
// against the same opponent, on one track, and (race.control_action >= 0) the control ego's: the
// same ego taking that action at every decision.
//   job spec   {"config", "track_dir", "population", "space", "model"}: the canonical YAML and
//              asset names
//   payload    start index (jobs::EncodeTaskIndex)  →  result RaceOutcome (tag "RCE3")
//
// Agents. Egos: P_DPP3 (fresh DPP points of P_no that no training tree used), or P_DPP1 when the
// run drew no evaluation subsets. Opponent kinds (race.opponents): non_gt — a P_DPP4 (or
// P_DPP2) point, kept; random — a θ drawn from P_all, one per opponent variant; unseen — a
// planner of another kind (race.unseen: the Frenet-frame sampling planner, or pure pursuit of
// the demo's line, blind to the ego), at speed scales 0.85..1.0 over the variants.
// Starts: every (ego variant, opponent variant) pairing × race.lines start lines × race.sides.
// Start line L is an arc length drawn from Rng(DeriveSeed(StageSeed(run.seed, race), L)), the
// same for every pairing; side_by_side (the paper's): both cars on the line at lateral ±lateral_m
// (side 0: the ego on the left), redrawn from the same stream until both footprints, grown by
// 0.1 m, are clear of the walls; staggered: side 0 the ego enumerate.gap_m behind, side 1 ahead.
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
#include "common/objective/space.h"
#include "common/planner/frenet_planner.h"
#include "common/stages/enumerate.h"
#include "common/stages/race.h"
#include "common/stages/synthesize.h"

namespace gtos::tasks {

inline constexpr const char* kKindRace = stages::kRaceKind;

struct RaceStart {
  int kind;  // index into the opponent kinds
  int ego;   // ego variant index
  int opp;   // opponent variant index
  int side;  // side_by_side: 0 the ego left, 1 right; staggered: 0 the ego behind, 1 ahead
  int line;  // start line
};

// The stage's constant model on one track, built the same way by the coordinator and by every
// worker.
struct RaceModel {
  RaceModel(const config::RunConfig& config, const std::filesystem::path& population_csv,
            const std::filesystem::path& space_json, const std::filesystem::path& track_dir,
            const std::filesystem::path& lut_path, const std::filesystem::path& model_path);
  RaceModel(const RaceModel&) = delete;
  RaceModel& operator=(const RaceModel&) = delete;

  const std::string& Kind(const RaceStart& t) const { return kinds[static_cast<std::size_t>(t.kind)]; }
  int EgoId(const RaceStart& t) const { return egos[static_cast<std::size_t>(t.ego)]; }
  // The opponent's population id; -1 for an unseen one (not in the population).
  int OpponentId(const RaceStart& t) const;
  objective::OpponentSpec Opponent(const RaceStart& t) const;
  // The two cars' starts (car 0 the ego) of a start.
  void Starts(const RaceStart& t, CarStart out[2]) const;

  config::RunConfig config;
  game::ObjectiveGameConfig g;
  std::vector<std::string> kinds;
  objective::Population pop;
  objective::ObjectiveSpace space;
  objective::RaceWorld world;
  RaceLine unseen_line;  // what the unseen opponents follow
  nn::MlpModel model;
  objective::OnlineRaceConfig online;
  std::vector<int> egos, non_gt;   // population ids
  std::vector<double> line_s;      // start line arc lengths
  std::vector<int> random_opp;     // population ids
  std::vector<PurePursuit> pursuit;
  std::vector<FrenetPlanner> frenet;
  std::vector<RaceStart> starts;
};

// Both races of one start.
struct RaceOutcome {
  objective::OnlineRaceResult gt, non_gt;
  bool has_control = false;             // race.control_action >= 0
  objective::OnlineRaceResult control;  // the ego taking race.control_action at every decision
};
std::string EncodeRaceOutcome(const RaceOutcome& o);
RaceOutcome DecodeRaceOutcome(std::string_view bytes);

// The race job "<run_id>/<stage>/0": track, population.csv, objective_space.json and the model.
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

// The layout hash a run's regret model must carry.
std::string ModelLayoutHash(const config::RunConfig& config);

}  // namespace gtos::tasks
