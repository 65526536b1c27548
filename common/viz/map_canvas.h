// Pictures of a track: the map cropped to the track, lines and driven paths on top, PNG out.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common/track/track.h"

namespace gtos {

struct Rgb {
  unsigned char r = 0, g = 0, b = 0;
};

class MapCanvas {
 public:
  // Crops the map to the track's centerline extent plus margin and scales it so that the
  // longer side is about target_px pixels.
  explicit MapCanvas(const TrackModel& track, double margin_m = 3.0, int target_px = 1400);
  // A square window of +-half_size_m around (cx, cy) (a follow camera).
  MapCanvas(const TrackModel& track, double cx, double cy, double half_size_m, int target_px);
  ~MapCanvas();
  MapCanvas(const MapCanvas&) = delete;
  MapCanvas& operator=(const MapCanvas&) = delete;

  void DrawPolyline(const std::vector<double>& x, const std::vector<double>& y, Rgb color,
                    int thickness, bool closed);
  // A path coloured by a scalar (e.g. speed) with a colour bar labelled `label`.
  void DrawColoredPath(const std::vector<double>& x, const std::vector<double>& y,
                       const std::vector<double>& value, double vmin, double vmax,
                       const std::string& label, int thickness = 3);
  void DrawMarker(double x, double y, Rgb color, int radius);
  void DrawText(const std::string& text, int row, Rgb color = {0, 0, 0});
  void DrawLegendEntry(const std::string& text, Rgb color, int row);
  // Writes the picture; throws gtos::Error naming the file when it cannot be written.
  void Save(const std::filesystem::path& path) const;

  int width() const;
  int height() const;
  // Raw BGR pixels (for video frames).
  const unsigned char* data() const;

 private:
  struct Impl;
  void Init(const TrackModel& track, double xmin, double xmax, double ymin, double ymax, int target_px);
  std::unique_ptr<Impl> impl_;
};

}  // namespace gtos
