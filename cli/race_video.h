// MJPG video of a race, one frame per 40 ms of simulated time: the map, both cars, their chosen
// paths, the last plan's candidates faint. Shared by `gtos race` and `gtos race-replay`.
#pragma once

#include <string>

#include <opencv2/videoio.hpp>

#include "common/planner/rollout.h"
#include "common/track/track.h"

namespace gtos::cli {

// Written atomically, as every output: the frames go to a temporary file next to the target
// (".<name>.partial-<pid>.avi", the extension kept for OpenCV's container choice), renamed over
// the target by Finish(). A writer destroyed without Finish() (an error mid-race) removes its
// temporary file and leaves the target as it was.
class RaceVideoWriter {
 public:
  RaceVideoWriter(const TrackModel& track, const std::string& path);
  ~RaceVideoWriter();
  RaceVideoWriter(const RaceVideoWriter&) = delete;
  RaceVideoWriter& operator=(const RaceVideoWriter&) = delete;
  // A StepObserver's body. Throws gtos::Error naming the file when it cannot be written.
  void Frame(const World& world, const RaceSnapshot& snap, const PlannerScratch& scratch);
  // A second text line under the clock, from this frame on (e.g. the racer's last decision).
  void SetCaption(std::string caption) { caption_ = std::move(caption); }
  // Closes the video and renames it into place. Throws gtos::Error naming the file.
  void Finish();

 private:
  std::string caption_;
  const TrackModel& track_;
  std::string path_, temp_;
  cv::VideoWriter writer_;
  bool finished_ = false;
};

}  // namespace gtos::cli
