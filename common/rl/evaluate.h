// The Table 1 protocol for a policy (issue 15): N trials on a track from slightly different
// starts (RacingEnv's start distribution, trial i drawn from DeriveSeed(seed, i), so every agent
// evaluated with the same seed gets the same starts), the policy acting on its own training
// observations; success = the env's laps (2) without collision within its time limit.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/rl/policy.h"
#include "common/rl/racing_env.h"

namespace gtos::rl {

struct TrialOptions {
  int trials = 20;
  std::uint64_t seed = 1;
  bool deterministic = true;  // the mode of the policy (argmax / mean); false: sampled
  int laps = 0;               // 0: the policy's training laps
  double time_limit = 0.0;    // 0: the env's
  int record_every = 0;       // record the path every k steps (0: never)
};

struct TrialResult {
  int trial = 0;
  CarStart start;
  bool success = false;
  bool collision = false;
  CollisionKind collision_kind = CollisionKind::kNone;
  bool diverged = false;  // the dynamics spun up (racing_env.h), counted as a collision
  bool timed_out = false;
  int laps_completed = 0;
  std::vector<double> lap_times;
  double race_time = 0.0;  // the laps' total time (success only)
  double sim_time = 0.0;
  double progress = 0.0;
  double max_speed = 0.0;
  std::vector<double> path_x, path_y, path_v;
};

struct TrialSummary {
  int trials = 0, successes = 0;
  double success_rate = 0.0;
  double time_mean = 0.0, time_sd = 0.0;  // over successes; SD with n − 1 (0 for one success)
  nlohmann::json ToJson() const;
};

// The start of trial `trial` on a track (for the policy and for any other agent of a table).
CarStart TrialStart(const TrackModel& track, const RacingEnvConfig& config, std::uint64_t seed, int trial);

// One episode of the policy (runner) in env from `start` (LiDAR noise from noise_seed; rng for
// sampled actions).
TrialResult RunPolicyEpisode(RacingEnv* env, PolicyRunner* runner, const CarStart& start, std::uint64_t noise_seed,
                             bool deterministic, Rng* rng, int record_every);

// The policy's env description as a racing config (one-line error naming `where` otherwise),
// with laps / time_limit overridden where the options give them.
RacingEnvConfig PolicyRacingConfig(const PolicyModel& policy, const std::string& where, int laps = 0,
                                   double time_limit = 0.0);

std::vector<TrialResult> RunPolicyTrials(const TrackModel& track, const PolicyModel& policy, const TrialOptions& options,
                                         const std::string& where = "policy");
TrialSummary Summarize(const std::vector<TrialResult>& trials);

}  // namespace gtos::rl
