// The picture of one replayed start of the race stage (the paper's Fig. 4: a decision and its
// effect on the race): both egos' paths from the same snapshot, the opponent's in each race, the
// GT ego's decision points with their actions and new V, around every pose of both races.
// Written by the race stage (figures/<folder>_decision_effect.png) and by `gtos race-replay
// --render`.
#pragma once

#include <filesystem>

#include "common/tasks/race_task.h"
#include "common/track/track.h"

namespace gtos::report {

// Throws gtos::Error naming the file when it cannot be written.
void RenderRaceReplay(const tasks::RaceReplay& replay, const TrackModel& track, const std::filesystem::path& png);

}  // namespace gtos::report
