// Makes a given line drivable for a car of finite width: the shipped TUM race lines pass as close
// as 0.15 m to a wall pixel (tracks/README pitfall 2), which a 0.31 m wide footprint cannot
// follow. Each point is shifted along the line's normal until the walls measured on the map, on
// both sides, are at least `clearance` away (or centred where the corridor is narrower), and the
// shifts are smoothed so the line stays smooth.
#pragma once

#include "common/track/track.h"

namespace gtos {

struct ClearanceReport {
  int points_moved = 0;
  double max_shift = 0.0;            // m
  double min_clearance_before = 0.0; // m, wall distance along the normals
  double min_clearance_after = 0.0;
};

// Wall distances from (x, y) along +n (left) and -n (right), marching on the map; capped at cap.
void NormalWallDistances(const OccupancyMap& map, double x, double y, double nx, double ny,
                         double cap, double* left, double* right);

RaceLine EnforceClearance(const RaceLine& line, const TrackModel& track, double clearance,
                          ClearanceReport* report = nullptr);

}  // namespace gtos
