// Collisions: the car footprint against the map's walls, and rectangle-rectangle between cars.
//
// Deliberate difference from f1tenth_gym: the gym detects wall contact with an iTTC test on the
// LiDAR scan (ttc < 0.005 s, with half the wheelbase as the car's half-length: issue #91 false
// positives). GTOS tests the actual 0.58 x 0.31 footprint: the car touches a wall when the centre
// of an obstacle cell lies inside its rectangle (or the rectangle leaves the map). Car-car
// contact is exact (separating axis theorem on two oriented rectangles), like the gym's GJK.
#pragma once

#include "common/sim/lidar.h"
#include "common/track/occupancy_map.h"

namespace gtos {

// True when the two oriented rectangles overlap (touching counts).
bool BoxesOverlap(const OrientedBox& a, const OrientedBox& b);

// True when an obstacle cell centre lies inside the box or part of the box is off the map.
// Fast paths on the distance transform (the clearance at the centre above the half diagonal; at
// the centres of circles covering the box above their radii) decide most boxes; the rest are
// decided cell by cell, skipping cells the distance transform proves free. Always the same answer
// as BoxHitsMapExact (tested).
bool BoxHitsMap(const OccupancyMap& map, const OrientedBox& box);

// The reference: every cell of the box's bounding rectangle in grid axes, no shortcuts.
bool BoxHitsMapExact(const OccupancyMap& map, const OrientedBox& box);

// The planner's footprint test of a sampled path: true when the box (length x width) at any of
// the poses j in [first, n) (centre x[j], y[j], heading yaw[j]) touches a wall, i.e. when
// BoxHitsMap is true at one of them. A pretest on the clearance at each pose's centre cell (above
// the half diagonal: free; below the half width: contact) leaves few poses to BoxHitsMap.
bool PathHitsMap(const OccupancyMap& map, const double* x, const double* y, const double* yaw, int first,
                 int n, double length, double width);

}  // namespace gtos
