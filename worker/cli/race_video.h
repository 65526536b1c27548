// MJPG video of a race, one frame per 40 ms of simulated time: the map, both cars, their chosen
// paths, the last plan's candidates faint. Shared by `gtos race` and `gtos race-replay`.
#pragma once

#include <string>

#include <opencv2/videoio.hpp>

#include "common/planner/rollout.h"
#include "common/track/track.h"

namespace gtos::cli {

class RaceVideoWriter {
 public:
  RaceVideoWriter(const TrackModel& track, const std::string& path) : track_(track), path_(path) {}
  // A StepObserver's body. Throws gtos::Error naming the file when it cannot be written.
  void Frame(const World& world, const RaceSnapshot& snap, const PlannerScratch& scratch);
  // A second text line under the clock, from this frame on (e.g. the racer's last decision).
  void SetCaption(std::string caption) { caption_ = std::move(caption); }

 private:
  std::string caption_;
  const TrackModel& track_;
  std::string path_;
  cv::VideoWriter writer_;
};

}  // namespace gtos::cli
