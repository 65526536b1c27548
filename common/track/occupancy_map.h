// A ROS map_server occupancy grid (YAML + image), binarised, with its Euclidean distance
// transform. Constant after load; shared read-only by every rollout.
//
// Grid convention: cell (col, row) with row 0 at the BOTTOM of the image (world +y up), so that
//   col = floor(u / res), row = floor(v / res), (u, v) = R(-yaw) * ((x, y) - origin).
// This is the ROS convention and equals the gym's flip-then-index.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace gtos {

enum class MapBinarization {
  // ROS map_server: occupancy p = (255 - v) / 255 (or v / 255 when negate = 1); a cell is an
  // obstacle when p > occupied_thresh. "Unknown" cells (free_thresh <= p <= occupied_thresh,
  // the anti-aliased edges of the F1TENTH maps) count as free.
  kRosThresholds,
  // f1tenth_gym: grey value <= 128 is an obstacle, negate and thresholds ignored.
  kGym128,
};

struct MapMetadata {
  std::filesystem::path yaml_path;
  std::filesystem::path image_path;
  double resolution = 0.0;  // m / cell
  double origin_x = 0.0, origin_y = 0.0, origin_yaw = 0.0;
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
};

// The largest map image: checked from the PNG/PGM header before the image is decoded (a
// 400 KB PNG can declare 20000 x 20000 pixels; tracks reach every worker as assets). The
// shipped maps are 2000 x 2000.
inline constexpr std::uint64_t kMaxMapPixels = std::uint64_t{4096} * 4096;
inline constexpr std::uint64_t kMaxMapSide = 16384;

// Parses and validates a map YAML. Throws gtos::Error naming the file and key.
MapMetadata ReadMapYaml(const std::filesystem::path& yaml_path);

class OccupancyMap {
 public:
  static OccupancyMap Load(const std::filesystem::path& yaml_path,
                           MapBinarization binarization = MapBinarization::kRosThresholds);
  // For synthetic maps in tests: occupied[row * width + col] with row 0 at the bottom.
  static OccupancyMap FromGrid(int width, int height, double resolution, double origin_x,
                               double origin_y, double origin_yaw,
                               const std::vector<std::uint8_t>& occupied);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  double inv_resolution() const { return inv_resolution_; }
  double origin_x() const { return origin_x_; }
  double origin_y() const { return origin_y_; }
  double origin_yaw() const { return origin_yaw_; }
  const MapMetadata& metadata() const { return metadata_; }

  // World point to continuous grid coordinates (cells, origin at the lower-left corner).
  void WorldToGrid(double x, double y, double* gx, double* gy) const {
    const double dx = x - origin_x_, dy = y - origin_y_;
    *gx = (cos_yaw_ * dx + sin_yaw_ * dy) * inv_resolution_;
    *gy = (-sin_yaw_ * dx + cos_yaw_ * dy) * inv_resolution_;
  }
  void GridToWorld(double gx, double gy, double* x, double* y) const {
    const double u = gx * resolution_, v = gy * resolution_;
    *x = origin_x_ + cos_yaw_ * u - sin_yaw_ * v;
    *y = origin_y_ + sin_yaw_ * u + cos_yaw_ * v;
  }
  // Index of the cell holding a world point, or sentinel_index() outside the map.
  std::int64_t CellIndex(double x, double y) const {
    double gx, gy;
    WorldToGrid(x, y, &gx, &gy);
    const double c = std::floor(gx), r = std::floor(gy);
    if (c < 0 || r < 0 || c >= width_ || r >= height_) return sentinel_index();
    return static_cast<std::int64_t>(r) * width_ + static_cast<std::int64_t>(c);
  }
  std::int64_t sentinel_index() const { return static_cast<std::int64_t>(width_) * height_; }

  bool Occupied(std::int64_t index) const { return occupied_[index] != 0; }
  // Out-of-map points count as occupied (GTOS: the map edge is a wall; the gym wraps to the
  // last cell instead).
  bool OccupiedAt(double x, double y) const { return Occupied(CellIndex(x, y)); }
  // Distance in cells from a cell's centre to the nearest obstacle cell's centre (exact
  // Euclidean transform); 0 in obstacles and outside the map.
  float DistanceCells(std::int64_t index) const { return edt_cells_[index]; }
  double DistanceMetres(double x, double y) const {
    return static_cast<double>(edt_cells_[CellIndex(x, y)]) * resolution_;
  }
  // Raw arrays: width*height entries plus one sentinel (occupied, distance 0) at the end.
  const float* edt_cells() const { return edt_cells_.data(); }
  const std::uint8_t* occupied() const { return occupied_.data(); }
  // Compact copies for the footprint tests (a plan's few square metres of them stay in cache):
  // the distance transform in quarter cells rounded down, floor(4 D), saturated at 255
  // (width*height entries plus the sentinel, 0; 0 only in obstacles, free cells have D >= 1);
  // and the obstacle cells as bits in 64 x 8 blocks, one 64-byte cache line each: the word of
  // row r and columns 64 w .. 64 w + 63 is ObstacleWord(r, w) (bit c % 64 for column c), so the
  // rows of a footprint share a few cache lines.
  const std::uint8_t* clearance_quarters() const { return clearance_.data(); }
  std::uint64_t ObstacleWord(int row, int w) const {
    return obstacle_bits_[(static_cast<std::size_t>(row >> 3) * bit_words_ + w) * 8 + (row & 7)];
  }
  int bit_words_per_row() const { return bit_words_; }
  double origin_cos() const { return cos_yaw_; }
  double origin_sin() const { return sin_yaw_; }

 private:
  void Finish();  // computes the distance transform and the sentinel

  MapMetadata metadata_;
  int width_ = 0, height_ = 0;
  double resolution_ = 0.0, inv_resolution_ = 0.0;
  double origin_x_ = 0.0, origin_y_ = 0.0, origin_yaw_ = 0.0;
  double cos_yaw_ = 1.0, sin_yaw_ = 0.0;
  std::vector<std::uint8_t> occupied_;
  std::vector<float> edt_cells_;
  std::vector<std::uint8_t> clearance_;
  std::vector<std::uint64_t> obstacle_bits_;
  int bit_words_ = 0;
};

}  // namespace gtos
