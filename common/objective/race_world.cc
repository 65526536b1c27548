#include "common/objective/race_world.h"

#include <algorithm>
#include <cstdio>
#include <string>

namespace gtos::objective {

RaceWorld::RaceWorld(const std::filesystem::path& track_dir, const std::filesystem::path& lut_path)
    : track(TrackModel::Load(track_dir)),
      line(PlannerLine(track, vehicle)),
      lut(&SharedSpiralLut(lut_path, [](const std::string& m) { std::fprintf(stderr, "gtos: %s\n", m.c_str()); })) {}

CarStart RaceWorld::StartOnLine(double s, double v_cap) const {
  return Race::OnLine(line, s, 0.0, std::min(v_cap, line.SpeedAt(s)));
}

}  // namespace gtos::objective
