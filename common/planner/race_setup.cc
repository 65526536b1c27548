#include "common/planner/race_setup.h"

#include <mutex>
#include <optional>
#include <utility>

#include "common/control/solo_laps.h"
#include "common/core/install_dirs.h"

namespace gtos {

RaceLine PlannerLine(const TrackModel& track, const VehicleParams& vehicle) {
  return DriveLine(track, vehicle, VelocityProfileOptions{8.0, 0.8}, 0.0);
}

const SpiralLut& SharedSpiralLut(const std::filesystem::path& path, void (*log)(const std::string&)) {
  static std::once_flag once;
  static SpiralLut lut;
  std::call_once(once, [&] {
    const std::filesystem::path p = path.empty() ? SpiralLut::DefaultPath() : path;
    if (path.empty()) {
      // An installed GTOS ships the table (DefaultDeployDir()/spiral_lut_v*.bin, read-only):
      // nothing to build or write, even on a read-only root file system.
      if (std::optional<SpiralLut> shipped = SpiralLut::Load(DefaultDeployDir() / SpiralLut::FileName(), SpiralLutGrid{})) {
        lut = std::move(*shipped);
        return;
      }
    }
    bool rebuilt = false;
    std::string why;
    lut = SpiralLut::LoadOrBuild(p, SpiralLutGrid{}, &rebuilt, &why);
    if (rebuilt && log) log("built the spiral table (" + why + "): " + p.string());
  });
  return lut;
}

}  // namespace gtos
