// 2-D LiDAR by sphere tracing on the map's Euclidean distance transform (EDT).
//
// Each beam starts at the scan pose and repeatedly advances by the EDT value of the cell it is
// in (the distance to the nearest obstacle cell centre), until it lands in an obstacle cell
// (EDT 0) or has travelled max_range. The range is the travelled distance, like the gym's.
//
// Deliberate differences from f1tenth_gym (tests/data/golden/README.md quantifies them):
//  * Exact beam angles psi - fov/2 + i fov/(N-1). The gym quantises directions to a 2000-entry
//    table with 2pi/1999 spacing and truncation (errors up to 3 mrad). ScanGymReplica()
//    reproduces the gym's scan for parity tests.
//  * Outside the map counts as a hit at the border (the gym reads the last cell).
//  * Noise is added to every beam after the other cars are ray-cast (the gym adds it before,
//    so its car returns are exact), and each car has its own seeded generator (the gym re-seeds
//    every car with 12345 on reset).
//  * The fast kernel marches in float cell units. It matches the double-precision naive
//    reference marcher (fixed small steps) to about a cell (tested).
//
// Kernels: each beam's march is the same sequence of float operations whichever kernel runs it
// (no FMA: -ffp-contract=off, and the intrinsics multiply and add separately), so a beam's range
// does not depend on the kernel, the vector width or the other beams scanned with it. With
// AVX-512 (compile-time __AVX512F__) ScanMap marches two interleaved groups of 16 consecutive
// beams with gathers; elsewhere the portable kernel (ScanMapPortable, 32 lanes of plain C++ where
// a finished lane takes the next beam), which is also the reference the vector kernel is tested
// against bitwise.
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

  // Static-map ranges (m), fast kernel: many beams in flight, a finished lane takes the next beam.
  void ScanMap(const OccupancyMap& map, double x, double y, double yaw,
               std::span<float> ranges) const {
    ScanMapBeams(map, x, y, yaw, 0, config_.beams, ranges);
  }
  // Only beams [first, last) (the other entries of `ranges`, which holds all beams, are left as
  // they are): each the same number as in a full scan.
  void ScanMapBeams(const OccupancyMap& map, double x, double y, double yaw, int first, int last,
                    std::span<float> ranges) const;
  // The portable kernel (32 lanes of plain C++ that compilers vectorize), for tests: bitwise the
  // same ranges as ScanMapBeams.
  void ScanMapPortable(const OccupancyMap& map, double x, double y, double yaw, int first, int last,
                       std::span<float> ranges) const;
  static bool HasVectorKernel();  // true when ScanMapBeams runs the AVX-512 kernel
  // Beams whose direction has a positive component along the heading (|angle| < pi/2), the only
  // ones with a positive range rate for a car driving forward: [forward_begin, forward_end).
  int forward_begin() const { return forward_begin_; }
  int forward_end() const { return forward_end_; }
  // The same beams with a fixed-step march (step in cells), in double: the reference for tests.
  void ScanMapNaive(const OccupancyMap& map, double x, double y, double yaw,
                    std::span<float> ranges, double step_cells = 0.05) const;
  // Lowers each beam's range to its first hit on any of the boxes (exact ray/rectangle test,
  // only beams within a box's angular span are tested). A box containing the scan origin is
  // ignored.
  void CastBoxes(double x, double y, double yaw, std::span<const OrientedBox> boxes,
                 std::span<float> ranges) const {
    CastBoxesBeams(x, y, yaw, boxes, 0, config_.beams, ranges);
  }
  void CastBoxesBeams(double x, double y, double yaw, std::span<const OrientedBox> boxes, int first,
                      int last, std::span<float> ranges) const;
  // Adds N(0, noise_std^2) per beam and clamps to [0, max_range]. Beam i's draw is a pure
  // function of (seed, i) (counter-based: Mix64(seed + i * golden) through the normal table), so
  // the loop vectorizes and a scan's noise needs no generator state.
  void AddNoise(std::uint64_t seed, std::span<float> ranges) const {
    AddNoiseBeams(seed, 0, config_.beams, ranges);
  }
  void AddNoiseBeams(std::uint64_t seed, int first, int last, std::span<float> ranges) const;

  // The time to collision of a car at speed v: min(tau_max, min over the beams with
  // rdot = v cos(angle) > 0 of r / rdot), r the beam's range in the scan ScanMap + CastBoxes(boxes)
  // + AddNoise(seed) gives, without that whole scan: a beam is abandoned as soon as a lower bound
  // of its range (the distance marched so far, through the same float steps, the boxes, the
  // smallest noise) proves its r / rdot no smaller than the minimum so far. Bitwise the value
  // StepTimeToCollision computes on the full scan (tested). `scratch`: beams() floats.
  double MinTimeToCollision(const OccupancyMap& map, double x, double y, double yaw, double v,
                            std::span<const OrientedBox> boxes, std::uint64_t seed, double tau_max,
                            std::span<float> scratch) const;
  // The same with the portable kernel (for tests).
  double MinTimeToCollisionPortable(const OccupancyMap& map, double x, double y, double yaw, double v,
                                    std::span<const OrientedBox> boxes, std::uint64_t seed, double tau_max,
                                    std::span<float> scratch) const;

 private:
  LidarConfig config_;
  std::vector<double> angles_;
  std::vector<float> cos_, sin_;     // of the beam angles relative to the heading
  std::vector<double> cosd_, sind_;  // the same in double (ray/box tests)
  int forward_begin_ = 0, forward_end_ = 0;
  float noise_min_ = 0.0f;           // a lower bound of every beam's noise term sigma * z
  // The forward beams in the order MinTimeToCollision marches them (nearest to +-45 degrees
  // first, where walls parallel to the heading give the smallest r / rdot, so that the minimum
  // drops early and prunes the rest), with their float cos and sin in that order.
  std::vector<std::int32_t> ttc_order_, ttc_slot_;  // ttc_slot_[ttc_order_[j]] = j
  std::vector<float> ttc_cos_, ttc_sin_;

  // CastBoxesBeams writing beam i's range to out[slot[i]] (out[i] when slot is null).
  void CastBoxesInto(double x, double y, double yaw, std::span<const OrientedBox> boxes, int first, int last,
                     float* out, const std::int32_t* slot) const;

  double MinTimeToCollisionImpl(const OccupancyMap& map, double x, double y, double yaw, double v,
                                std::span<const OrientedBox> boxes, std::uint64_t seed, double tau_max,
                                std::span<float> scratch, bool portable) const;
};

// f1tenth_gym's ScanSimulator2D.scan (v0.2.1), reproduced for parity tests: quantised beam
// directions (theta_dis = 2000, table from linspace(0, 2pi, 2000), truncation, running index),
// the march in double with eps = 1e-4 m, no noise. Use a map loaded with kGym128.
void ScanGymReplica(const OccupancyMap& map, double x, double y, double yaw, int beams, double fov,
                    double max_range, std::span<double> ranges);

}  // namespace gtos
