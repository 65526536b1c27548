// What a race needs besides the track: the line the planners plan around and the spiral table.
#pragma once

#include <filesystem>
#include <string>

#include "common/planner/spiral_lut.h"
#include "common/sim/vehicle.h"
#include "common/track/track.h"

namespace gtos {

// The planners' reference line: the track's race line (or centerline) as it is, speed-capped at
// 80 % of mu g (common/control/solo_laps.h: DriveLine with min_clearance 0 — the lattice keeps
// its own distance to the walls; TUM's lines pass 0.14–0.16 m from wall cells in places, so a
// tracker that follows a line blindly wants the demo's line instead: SoloLapsOptions).
RaceLine PlannerLine(const TrackModel& track, const VehicleParams& vehicle);

// The process-wide spiral table: loaded from `path`, or by default from the installed data
// folder's prebuilt table (share/gtos/spiral_lut_v*.bin) when there is a valid one, else from
// SpiralLut::DefaultPath(); built and cached there on first use. `log` (may be null) is told
// when a build happens and why.
const SpiralLut& SharedSpiralLut(const std::filesystem::path& path = {},
                                 void (*log)(const std::string&) = nullptr);

}  // namespace gtos
