// The constant model of racing on one track, as every stage, worker and race client builds it:
// the track, the vehicle, the planners' reference line (PlannerLine) and the process-wide spiral
// table. Shared read-only; each thread makes its own Race (the mutable simulator and scratch).
#pragma once

#include <filesystem>

#include "common/planner/race_setup.h"
#include "common/planner/rollout.h"

namespace gtos::objective {

struct RaceWorld {
  // Loads the track folder (any folder in the F1TENTH format) and the spiral table (empty path:
  // SpiralLut::DefaultPath(), built and cached there on first use).
  RaceWorld(const std::filesystem::path& track_dir, const std::filesystem::path& lut_path);
  RaceWorld(const RaceWorld&) = delete;
  RaceWorld& operator=(const RaceWorld&) = delete;

  Race NewRace() const { return Race(track, line, *lut, vehicle); }
  // A car on the planner line at arc length s, heading along it, at min(v_cap, the line's speed).
  CarStart StartOnLine(double s, double v_cap) const;

  TrackModel track;
  VehicleParams vehicle;
  RaceLine line;
  const SpiralLut* lut = nullptr;
};

}  // namespace gtos::objective
