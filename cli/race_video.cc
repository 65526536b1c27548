#include "cli/race_video.h"

#include <sys/statvfs.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "common/core/error.h"
#include "common/viz/map_canvas.h"

namespace gtos::cli {

RaceVideoWriter::RaceVideoWriter(const TrackModel& track, const std::string& path) : track_(track), path_(path) {
  const std::filesystem::path p(path);
  if (p.filename().empty()) throw Error(path + ": --video needs a file name (an .avi path)");
  temp_ = (p.parent_path() / ("." + p.stem().string() + ".partial-" + std::to_string(::getpid()) + p.extension().string()))
              .string();
}

RaceVideoWriter::~RaceVideoWriter() {
  if (finished_) return;
  if (writer_.isOpened()) writer_.release();
  std::error_code ec;
  std::filesystem::remove(temp_, ec);
}

namespace {

// OpenCV's writer reports no failed write: the file it leaves must be as long as its RIFF header
// says (a full disk leaves it short, or without a header).
void CheckVideoComplete(const std::string& temp, const std::string& path) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(temp, ec);
  unsigned char h[8] = {0};
  if (std::FILE* f = std::fopen(temp.c_str(), "rb")) {
    if (std::fread(h, 1, 8, f) != 8) h[0] = 0;
    std::fclose(f);
  }
  const std::uint64_t riff = static_cast<std::uint64_t>(h[4]) | static_cast<std::uint64_t>(h[5]) << 8 |
                             static_cast<std::uint64_t>(h[6]) << 16 | static_cast<std::uint64_t>(h[7]) << 24;
  if (!ec && std::memcmp(h, "RIFF", 4) == 0 && riff + 8 == size) return;
  struct statvfs fs{};
  const std::filesystem::path dir = std::filesystem::path(temp).parent_path();
  const bool full = statvfs(dir.empty() ? "." : dir.c_str(), &fs) == 0 && fs.f_bavail == 0;
  std::filesystem::remove(temp, ec);
  throw Error(path + (full ? ": no space left on device (the video stopped at " + std::to_string(size) +
                                 " bytes; free space on that file system or write elsewhere)"
                           : ": the video was not written completely (" + std::to_string(size) + " bytes; check the disk)"));
}

}  // namespace

void RaceVideoWriter::Finish() {
  if (finished_) return;
  finished_ = true;
  if (!writer_.isOpened()) return;  // no frame: no video
  writer_.release();
  CheckVideoComplete(temp_, path_);
  std::error_code ec;
  std::filesystem::rename(temp_, path_, ec);
  if (ec) {
    std::filesystem::remove(temp_, ec);
    throw Error(path_ + ": cannot move the video into place (" + ec.message() + "; is the path a directory?)");
  }
}

void RaceVideoWriter::Frame(const World& world, const RaceSnapshot& snap, const PlannerScratch& scratch) {
  if (world.state().step % 4 != 0) return;  // 25 fps of simulated time
  MapCanvas canvas(track_, 3.0, 900);
  const double* x;
  const double* y;
  for (int k = 0; k < PlannerConfig::kSpatial; ++k) {
    if (!scratch.feasible(k)) continue;
    LatticePlanner::CandidatePath(scratch, k, &x, &y);
    canvas.DrawPolyline(std::vector<double>(x, x + PlannerConfig::kSamples),
                        std::vector<double>(y, y + PlannerConfig::kSamples), {200, 200, 230}, 1, false);
  }
  const Rgb colors[2] = {{220, 40, 40}, {40, 90, 220}};
  for (int i = 0; i < world.state().num_cars; ++i) {
    const PlannerMemory& m = snap.planners[i];
    const FrenetMemory& f = snap.frenet[i];  // a car driven by the Frenet planner: its trajectory
    if (f.has_plan) {
      canvas.DrawPolyline(std::vector<double>(f.px.begin(), f.px.end()),
                          std::vector<double>(f.py.begin(), f.py.end()), colors[i], 2, false);
    } else {
      canvas.DrawPolyline(std::vector<double>(m.px.begin(), m.px.end()),
                          std::vector<double>(m.py.begin(), m.py.end()), colors[i], 2, false);
    }
    const VehicleState& s = world.state().cars[i].x;
    canvas.DrawMarker(s[kX], s[kY], colors[i], 5);
  }
  char buf[128];
  std::snprintf(buf, sizeof(buf), "t = %.2f s   ego (red) %.1f m/s   opp (blue) %.1f m/s", world.state().time,
                world.state().cars[0].x[kV], world.state().num_cars > 1 ? world.state().cars[1].x[kV] : 0.0);
  canvas.DrawText(buf, 0);
  if (!caption_.empty()) canvas.DrawText(caption_, 1);
  cv::Mat frame(canvas.height(), canvas.width(), CV_8UC3, const_cast<unsigned char*>(canvas.data()));
  if (!writer_.isOpened()) {
    writer_.open(temp_, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, frame.size());
    if (!writer_.isOpened()) throw Error(path_ + ": cannot open the video for writing (use an .avi path in an existing folder)");
  }
  writer_.write(frame);
}

}  // namespace gtos::cli
