// Writes synthetic track folders in the F1TENTH format (map YAML + PNG with two drawn boundary
// lines, centerline CSV, optional TUM race line CSV), so tests can check that everything that
// reads a track works on tracks other than the shipped four.
#pragma once

#include <filesystem>
#include <string>

namespace gtos::testing {

struct SyntheticTrackSpec {
  std::string name = "Synth";
  double radius = 14.0;        // mean radius of the centerline loop (m)
  double wobble = 0.18;        // relative radius modulation r = R (1 + wobble sin(lobes t))
  int lobes = 3;
  double aspect = 1.4;         // x stretch
  double half_width = 1.1;     // wall distance from the centerline (m)
  double resolution = 0.05;    // m / pixel
  double line_px = 3.0;        // drawn boundary thickness (px); 0: no walls
  bool clockwise = false;
  bool with_raceline = true;   // the race line CSV is the centerline at raceline_speed
  double raceline_speed = 4.0;
  double origin_yaw = 0.0;
  // Translation of the whole track (centerline, walls, map origin); with a multiple of the
  // resolution the drawn map is the same image.
  double offset_x = 0.0, offset_y = 0.0;
  // A centerline CSV width other than the default 1.1 m on both sides (< 0: keep 1.1).
  double csv_width = -1.0;
};

// An "unseen" track unlike the shipped ones: clockwise, four lobes, no race line CSV, a narrower
// corridor (0.9 m to the walls) on a coarser map (0.08 m/px).
SyntheticTrackSpec UnseenNoLineSpec();

// Creates dir/<name>/ and returns that folder.
std::filesystem::path WriteSyntheticTrack(const std::filesystem::path& dir,
                                          const SyntheticTrackSpec& spec);

}  // namespace gtos::testing
