// 2-D LiDAR by sphere tracing on the map's Euclidean distance transform (EDT).
//
// Each beam starts at the scan pose and repeatedly advances by the EDT value of the cell it is
// in (the distance to the nearest obstacle cell centre), until it lands in an obstacle cell
// (EDT 0) or has travelled max_range. The range is the travelled distance, like the gym's.
//
// Deliberate differences from f1tenth_gym (reference/golden/README.md quantifies them):
//  * Exact beam angles psi - fov/2 + i fov/(N-1). The gym quantises directions to a 2000-entry
//    table with 2pi/1999 spacing and truncation (errors up to 3 mrad). ScanGymReplica()
//    reproduces the gym's scan for parity tests.
//  * Outside the map counts as a hit at the border (the gym reads the last cell).
//  * Noise is added to every beam after the other cars are ray-cast (the gym adds it before,
//    so its car returns are exact), and each car has its own seeded generator (the gym re-seeds
//    every car with 12345 on reset).
//  * The fast kernel marches in float cell units. It matches the double-precision naive
//    reference marcher (fixed small steps) to about a cell (tested).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "common/core/random.h"
#include "common/track/occupancy_map.h"

namespace gtos {

struct LidarConfig {
  int beams = 1080;
  double fov = 4.7;          // rad, centred on the heading
  double max_range = 30.0;   // m
  double noise_std = 0.01;   // m, Gaussian, per beam
  void Validate() const;
};

// An oriented rectangle (a car's footprint): centre, heading, length along the heading, width.
struct OrientedBox {
  double x = 0.0, y = 0.0, yaw = 0.0, length = 0.58, width = 0.31;
};

// The constant part of a LiDAR: beam directions relative to the heading. Scans write into
// caller-owned buffers and allocate nothing.
class Lidar {
 public:
  explicit Lidar(const LidarConfig& config = {});

  const LidarConfig& config() const { return config_; }
  int beams() const { return config_.beams; }
  double BeamAngle(int i) const { return angles_[static_cast<std::size_t>(i)]; }  // rel. heading
  double BeamCos(int i) const { return cosd_[static_cast<std::size_t>(i)]; }

  // Static-map ranges (m), fast kernel: 32 beams in flight, a finished lane takes the next beam.
  void ScanMap(const OccupancyMap& map, double x, double y, double yaw,
               std::span<float> ranges) const;
  // The same beams with a fixed-step march (step in cells), in double: the reference for tests.
  void ScanMapNaive(const OccupancyMap& map, double x, double y, double yaw,
                    std::span<float> ranges, double step_cells = 0.05) const;
  // Lowers each beam's range to its first hit on any of the boxes (exact ray/rectangle test,
  // only beams within a box's angular span are tested). A box containing the scan origin is
  // ignored.
  void CastBoxes(double x, double y, double yaw, std::span<const OrientedBox> boxes,
                 std::span<float> ranges) const;
  // Adds N(0, noise_std^2) per beam and clamps to [0, max_range]. Beam i's draw is a pure
  // function of (seed, i) (counter-based: Mix64(seed + i * golden) through the normal table), so
  // the loop vectorizes and a scan's noise needs no generator state.
  void AddNoise(std::uint64_t seed, std::span<float> ranges) const;

 private:
  LidarConfig config_;
  std::vector<double> angles_;
  std::vector<float> cos_, sin_;     // of the beam angles relative to the heading
  std::vector<double> cosd_, sind_;  // the same in double (ray/box tests)
};

// f1tenth_gym's ScanSimulator2D.scan (v0.2.1), reproduced for parity tests: quantised beam
// directions (theta_dis = 2000, table from linspace(0, 2pi, 2000), truncation, running index),
// the march in double with eps = 1e-4 m, no noise. Use a map loaded with kGym128.
void ScanGymReplica(const OccupancyMap& map, double x, double y, double yaw, int beams, double fov,
                    double max_range, std::span<double> ranges);

}  // namespace gtos
