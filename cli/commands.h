// Subcommands of the `gtos` executable. Each registers its options on the CLI11 app and runs
// when selected; errors are gtos::Error exceptions, reported by main.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "common/sim/world.h"
#include "common/track/track.h"

namespace gtos::cli {

// Registers `gtos sim`; returns the function that runs it after parsing.
std::function<int()> RegisterSim(CLI::App* app);
// Registers `gtos raceline` (minimum-curvature race line of a track).
std::function<int()> RegisterRaceline(CLI::App* app);
// Registers `gtos race`.
std::function<int()> RegisterRace(CLI::App* app);
// Registers `gtos race-replay` (one start of a run's race stage, drawn and as video).
std::function<int()> RegisterRaceReplay(CLI::App* app);
// Registers `gtos pull-model` (fetch and verify the newest model of a name from the bus).
std::function<int()> RegisterPullModel(CLI::App* app);
// Registers `gtos run` (the whole offline pipeline as local processes on loopback DDS).
std::function<int()> RegisterRun(CLI::App* app);
// Registers `gtos monitor` (live progress of running jobs and the worker list).
std::function<int()> RegisterMonitor(CLI::App* app);
// Registers `gtos report` (the paper's tables of one or more runs, as Markdown or JSON).
std::function<int()> RegisterReport(CLI::App* app);

// Solo laps driven by the lattice planner (`gtos sim --agent`).
struct SoloAgentResult {
  int laps_completed = 0;
  std::vector<double> lap_times;
  bool collision = false;
  CollisionKind collision_kind = CollisionKind::kNone;
  double collision_time = 0.0, time = 0.0, progress = 0.0, max_speed = 0.0;
  double line_profile_lap_time = 0.0;
  std::vector<double> path_x, path_y, path_v;
};
SoloAgentResult RunSoloAgent(const TrackModel& track, const std::string& agent_file, int laps,
                             double start_s, double time_limit, std::uint64_t seed);
// The same with the Frenet-frame planner (`gtos sim --frenet`) on the demo's line.
SoloAgentResult RunSoloFrenet(const TrackModel& track, int laps, double start_s, double time_limit,
                              std::uint64_t seed, double speed_scale);

}  // namespace gtos::cli
