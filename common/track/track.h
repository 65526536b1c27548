// A track folder in the F1TENTH format (f1tenth_racetracks):
//   <Name>_map.yaml + image     ROS map_server occupancy grid (the walls)
//   <Name>_centerline.csv       x_m, y_m, w_tr_right_m, w_tr_left_m      (required)
//   <Name>_raceline.csv         s_m; x_m; y_m; psi_rad; kappa_radpm; vx_mps; ax_mps2 (optional)
// <Name> is the folder name; when that does not match, the folder must hold exactly one
// *_map.yaml and the other files are found by its prefix.
//
// TrackModel is the constant model of a track: loaded once, then shared read-only.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/track/occupancy_map.h"
#include "common/track/polyline.h"

namespace gtos {

struct Centerline {
  ClosedPolyline line;
  std::vector<double> w_right, w_left;  // CSV widths (the map's walls disagree; see README)
};

// A race line in the TUM format, without the closing duplicate row.
struct RaceLine {
  ClosedPolyline line;
  std::vector<double> s, psi, kappa, vx, ax;  // per point, psi with 0 along +x, CCW positive
  std::filesystem::path path;

  // Speed at arc length s (linear interpolation, wraps).
  double SpeedAt(double s) const;
};

struct TrackOptions {
  MapBinarization binarization = MapBinarization::kRosThresholds;
};

struct TrackFiles {
  std::string name;
  std::filesystem::path dir, map_yaml, centerline_csv, raceline_csv;  // raceline may not exist
};

// Finds the files of a track folder. Throws gtos::Error naming the folder and what is missing.
TrackFiles FindTrackFiles(const std::filesystem::path& dir);

Centerline ReadCenterlineCsv(const std::filesystem::path& path);
RaceLine ReadRaceLineCsv(const std::filesystem::path& path);

class TrackModel {
 public:
  static TrackModel Load(const std::filesystem::path& dir, const TrackOptions& options = {});
  // Assembles a track from parts (synthetic tracks in tests); validates like Load.
  static TrackModel FromParts(std::string name, OccupancyMap map, Centerline centerline,
                              std::optional<RaceLine> raceline);

  const std::string& name() const { return name_; }
  const TrackFiles& files() const { return files_; }
  const OccupancyMap& map() const { return map_; }
  const Centerline& centerline() const { return centerline_; }
  bool has_raceline() const { return raceline_.has_value(); }
  const RaceLine& raceline() const { return *raceline_; }
  // The line that Frenet progress is measured along: the race line when the track has one,
  // else the centerline.
  const ClosedPolyline& reference() const {
    return raceline_ ? raceline_->line : centerline_.line;
  }
  double length() const { return reference().length(); }

  // Drivable corridor: the free cells 4-connected to the first centerline point (the maps draw
  // only the two boundary lines, so the infield is free but not track).
  bool InCorridor(double x, double y) const {
    const std::int64_t i = map_.CellIndex(x, y);
    return i != map_.sentinel_index() && corridor_[i] != 0;
  }
  const std::vector<std::uint8_t>& corridor() const { return corridor_; }
  // Metres from (x, y) to the nearest wall cell centre (0 in a wall or outside the map).
  double WallDistance(double x, double y) const { return map_.DistanceMetres(x, y); }

  // A pose on the reference line: position at arc length s and the line's heading there.
  void PoseAt(double s, double* x, double* y, double* yaw) const;

  void SetRaceLine(RaceLine raceline);  // replaces the reference (e.g. an optimized line)

 private:
  void Validate();

  std::string name_;
  TrackFiles files_;
  OccupancyMap map_;
  Centerline centerline_;
  std::optional<RaceLine> raceline_;
  std::vector<std::uint8_t> corridor_;
};

}  // namespace gtos
