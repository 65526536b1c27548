#include "common/report/replay_figure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "common/viz/map_canvas.h"

namespace gtos::report {

namespace {

// A square window around every pose of both races (a race covers a few corners, not the track).
std::unique_ptr<MapCanvas> RaceWindow(const tasks::RaceReplay& r, const TrackModel& track) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto* race : {&r.gt, &r.non_gt}) {
    for (const auto& car : race->trajectories) {
      for (const PoseSample& p : car) {
        x0 = std::min(x0, p.x);
        x1 = std::max(x1, p.x);
        y0 = std::min(y0, p.y);
        y1 = std::max(y1, p.y);
      }
    }
  }
  if (x0 > x1) return std::make_unique<MapCanvas>(track);
  const double half = 0.5 * std::max(x1 - x0, y1 - y0) + 4.0;
  return std::make_unique<MapCanvas>(track, 0.5 * (x0 + x1), 0.5 * (y0 + y1), half, 1100);
}

}  // namespace

void RenderRaceReplay(const tasks::RaceReplay& r, const TrackModel& track, const std::filesystem::path& png) {
  const std::unique_ptr<MapCanvas> window = RaceWindow(r, track);
  MapCanvas& canvas = *window;
  const Rgb gt{220, 40, 40}, non_gt{240, 150, 20}, opp_gt{40, 90, 220}, opp_non_gt{140, 190, 240};
  auto draw = [&](const std::vector<PoseSample>& poses, Rgb color, int width) {
    std::vector<double> x, y;
    for (const PoseSample& p : poses) {
      x.push_back(p.x);
      y.push_back(p.y);
    }
    canvas.DrawPolyline(x, y, color, width, false);
    if (!x.empty()) canvas.DrawMarker(x.back(), y.back(), color, 6);
  };
  draw(r.non_gt.trajectories[1], opp_non_gt, 2);
  draw(r.non_gt.trajectories[0], non_gt, 2);
  draw(r.gt.trajectories[1], opp_gt, 2);
  draw(r.gt.trajectories[0], gt, 3);
  // The GT ego's decision points: its pose at the end of each segment before a decision.
  const auto& poses = r.gt.trajectories[0];
  char buf[240];
  for (std::size_t d = 0; d < r.gt.ego.actions.size() && d < r.gt.segment_end_s.size(); ++d) {
    const double t = r.gt.segment_end_s[d];
    const PoseSample* best = nullptr;
    for (const PoseSample& p : poses) {
      if (!best || std::abs(p.t - t) < std::abs(best->t - t)) best = &p;
    }
    if (best) canvas.DrawMarker(best->x, best->y, {0, 0, 0}, 4);
    std::snprintf(buf, sizeof buf, "decision %zu: %s, V = (%.2f, %.2f)", d + 1, objective::ActionName(r.gt.ego.actions[d]),
                  r.gt.ego.v[d + 1].v[0], r.gt.ego.v[d + 1].v[1]);
    canvas.DrawText(buf, static_cast<int>(d) + 2);
  }
  canvas.DrawLegendEntry("GT ego", gt, 0);
  canvas.DrawLegendEntry("its opponent", opp_gt, 1);
  canvas.DrawLegendEntry("non-GT ego", non_gt, 2);
  canvas.DrawLegendEntry("its opponent", opp_non_gt, 3);
  canvas.DrawLegendEntry("GT decisions", {0, 0, 0}, 4);
  canvas.DrawLegendEntry("(a dot: where a car ends)", {255, 255, 255}, 5);
  std::snprintf(buf, sizeof buf, "start %d vs %s #%d: GT ego %+.2f m%s", r.start, r.opponent_kind.c_str(), r.opp_id,
                r.gt.gap_m, r.gt.collision ? " (collision)" : "");
  canvas.DrawText(buf, 0);
  std::snprintf(buf, sizeof buf, "non-GT ego %+.2f m%s (the same start)", r.non_gt.gap_m,
                r.non_gt.collision ? " (collision)" : "");
  canvas.DrawText(buf, 1);
  canvas.Save(png);
}

}  // namespace gtos::report
