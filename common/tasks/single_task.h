// Table 1 of the paper (single agent, issue 15): each agent drives `laps` laps alone from the
// same slightly different starts (rl::TrialStart: the racing env's start distribution, trial i
// from DeriveSeed(seed, i)), on each track; success = the laps without collision within the
// env's time limit (laps x reference length / 2 m/s + 10 s), the time = the laps' total time.
//
// Task kind "single.trials" (role "worker"): the trials of one agent on one track.
//   job spec   {"tracks": [asset folders], "trials", "laps", "seed", "agents": [agent...]},
//              agent = {"name", "kind": "lattice" | "ppo" | "frenet", "theta": [8 numbers]
//              (lattice), "policy": asset name (ppo)}; assets: the tracks' files, the policies
//   payload    task index a x tracks + t  →  result JSON {"agent", "track", "trials": [...]}
// Task kind "single.ppo" (role "trainer", ppo_task.h) trains the PPO policies on the seen track.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/planner/agent.h"
#include "common/stages/single.h"

namespace gtos::tasks {

inline constexpr const char* kKindSingleTrials = stages::kSingleTrialsKind;

struct SingleAgent {
  std::string name;    // the row's label, e.g. "lattice (P_DPP3 #2)"
  std::string kind;    // "lattice", "ppo" or "frenet"
  AgentParams theta;   // lattice
  std::string policy;  // ppo: the policy's asset name
};

struct SingleTrial {
  int trial = 0;
  bool success = false, collision = false, timed_out = false;
  int laps_completed = 0;
  double race_time = 0.0;  // s, the laps' total time (success only)
  double progress = 0.0;   // m along the reference line
  double start_x = 0.0, start_y = 0.0, start_yaw = 0.0;
};

struct SingleResult {
  int agent = 0, track = 0;
  std::vector<SingleTrial> trials;
};

// Exact JSON codec (doubles round-trip); Decode throws gtos::Error on a malformed result.
std::string EncodeSingleResult(const SingleResult& r);
SingleResult DecodeSingleResult(std::string_view bytes);

// The job spec's agent list.
nlohmann::json SingleAgentsJson(const std::vector<SingleAgent>& agents);

}  // namespace gtos::tasks
