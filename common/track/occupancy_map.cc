#include "common/track/occupancy_map.h"

#include <algorithm>

#include <yaml-cpp/yaml.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/core/error.h"

namespace gtos {
namespace {

double RequireNumber(const YAML::Node& root, const std::string& key, const std::string& file) {
  const YAML::Node node = root[key];
  if (!node) throw Error(file + ": missing key '" + key + "' (a ROS map_server YAML needs it)");
  try {
    return node.as<double>();
  } catch (const YAML::Exception&) {
    throw Error(file + ": key '" + key + "' must be a number");
  }
}

}  // namespace

MapMetadata ReadMapYaml(const std::filesystem::path& yaml_path) {
  const std::string file = yaml_path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(yaml_path, ec)) {
    throw Error(file + ": map YAML not found (check the track folder)");
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw Error(file + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) throw Error(file + ": expected a YAML mapping with image, resolution, origin, ...");

  MapMetadata m;
  m.yaml_path = yaml_path;
  const YAML::Node image = root["image"];
  if (!image || !image.IsScalar() || image.as<std::string>().empty()) {
    throw Error(file + ": missing key 'image' (the map image file, relative to the YAML)");
  }
  std::filesystem::path img = image.as<std::string>();
  m.image_path = img.is_absolute() ? img : yaml_path.parent_path() / img;

  m.resolution = RequireNumber(root, "resolution", file);
  if (!(m.resolution > 0.0) || !std::isfinite(m.resolution)) {
    throw Error(file + ": 'resolution' must be a positive number of metres per pixel");
  }
  const YAML::Node origin = root["origin"];
  if (!origin) throw Error(file + ": missing key 'origin' ([x, y, yaw] of the lower-left pixel)");
  if (!origin.IsSequence() || origin.size() != 3) {
    throw Error(file + ": 'origin' must be a list of three numbers [x, y, yaw]");
  }
  try {
    m.origin_x = origin[0].as<double>();
    m.origin_y = origin[1].as<double>();
    m.origin_yaw = origin[2].as<double>();
  } catch (const YAML::Exception&) {
    throw Error(file + ": 'origin' must be a list of three numbers [x, y, yaw]");
  }
  if (!std::isfinite(m.origin_x) || !std::isfinite(m.origin_y) || !std::isfinite(m.origin_yaw)) {
    throw Error(file + ": 'origin' values must be finite");
  }
  const double negate = RequireNumber(root, "negate", file);
  if (negate != 0.0 && negate != 1.0) throw Error(file + ": 'negate' must be 0 or 1");
  m.negate = negate == 1.0;
  m.occupied_thresh = RequireNumber(root, "occupied_thresh", file);
  m.free_thresh = RequireNumber(root, "free_thresh", file);
  if (!(m.occupied_thresh > 0.0 && m.occupied_thresh < 1.0) ||
      !(m.free_thresh >= 0.0 && m.free_thresh <= m.occupied_thresh)) {
    throw Error(file + ": thresholds must satisfy 0 <= free_thresh <= occupied_thresh < 1");
  }
  return m;
}

OccupancyMap OccupancyMap::Load(const std::filesystem::path& yaml_path,
                                MapBinarization binarization) {
  OccupancyMap map;
  map.metadata_ = ReadMapYaml(yaml_path);
  const MapMetadata& m = map.metadata_;
  const std::string img_file = m.image_path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(m.image_path, ec)) {
    throw Error(img_file + ": map image not found (named by 'image' in " + yaml_path.string() + ")");
  }
  cv::Mat raw = cv::imread(img_file, cv::IMREAD_UNCHANGED);
  if (raw.empty()) throw Error(img_file + ": cannot decode the map image (expected PNG/PGM)");
  cv::Mat grey;
  if (raw.depth() == CV_16U) {
    raw.convertTo(raw, CV_8U, 1.0 / 257.0);
  } else if (raw.depth() != CV_8U) {
    throw Error(img_file + ": unsupported pixel depth (use 8- or 16-bit greyscale)");
  }
  if (raw.channels() == 1) {
    grey = raw;
  } else if (raw.channels() == 3) {
    cv::cvtColor(raw, grey, cv::COLOR_BGR2GRAY);
  } else if (raw.channels() == 4) {
    cv::cvtColor(raw, grey, cv::COLOR_BGRA2GRAY);
  } else {
    throw Error(img_file + ": unsupported channel count");
  }
  if (grey.cols < 2 || grey.rows < 2) throw Error(img_file + ": map image is too small");

  map.width_ = grey.cols;
  map.height_ = grey.rows;
  map.resolution_ = m.resolution;
  map.origin_x_ = m.origin_x;
  map.origin_y_ = m.origin_y;
  map.origin_yaw_ = m.origin_yaw;
  map.occupied_.assign(static_cast<std::size_t>(map.width_) * map.height_ + 1, 0);
  for (int r = 0; r < map.height_; ++r) {
    const std::uint8_t* src = grey.ptr<std::uint8_t>(map.height_ - 1 - r);  // flip: row 0 = bottom
    std::uint8_t* dst = map.occupied_.data() + static_cast<std::size_t>(r) * map.width_;
    for (int c = 0; c < map.width_; ++c) {
      const int v = src[c];
      bool occ;
      if (binarization == MapBinarization::kGym128) {
        occ = v <= 128;
      } else {
        const double p = m.negate ? v / 255.0 : (255.0 - v) / 255.0;
        occ = p > m.occupied_thresh;
      }
      dst[c] = occ ? 1 : 0;
    }
  }
  map.Finish();
  return map;
}

OccupancyMap OccupancyMap::FromGrid(int width, int height, double resolution, double origin_x,
                                    double origin_y, double origin_yaw,
                                    const std::vector<std::uint8_t>& occupied) {
  GTOS_CHECK(width > 0 && height > 0 && resolution > 0, "bad grid");
  GTOS_CHECK(occupied.size() == static_cast<std::size_t>(width) * height, "grid size");
  OccupancyMap map;
  map.width_ = width;
  map.height_ = height;
  map.resolution_ = resolution;
  map.origin_x_ = origin_x;
  map.origin_y_ = origin_y;
  map.origin_yaw_ = origin_yaw;
  map.metadata_.resolution = resolution;
  map.metadata_.origin_x = origin_x;
  map.metadata_.origin_y = origin_y;
  map.metadata_.origin_yaw = origin_yaw;
  map.occupied_ = occupied;
  for (auto& o : map.occupied_) o = o ? 1 : 0;
  map.occupied_.push_back(0);
  map.Finish();
  return map;
}

void OccupancyMap::Finish() {
  inv_resolution_ = 1.0 / resolution_;
  cos_yaw_ = std::cos(origin_yaw_);
  sin_yaw_ = std::sin(origin_yaw_);
  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  occupied_[n] = 1;  // sentinel: outside the map is a wall
  // OpenCV's exact (Felzenszwalb-Huttenlocher) L2 transform: distance from every non-zero
  // (free) pixel to the nearest zero (obstacle) pixel, in pixels.
  cv::Mat free_mask(height_, width_, CV_8U);
  for (int r = 0; r < height_; ++r) {
    std::uint8_t* row = free_mask.ptr<std::uint8_t>(r);
    for (int c = 0; c < width_; ++c) row[c] = occupied_[static_cast<std::size_t>(r) * width_ + c] ? 0 : 255;
  }
  cv::Mat dist;
  cv::distanceTransform(free_mask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  edt_cells_.assign(n + 1, 0.0f);
  for (int r = 0; r < height_; ++r) {
    const float* row = dist.ptr<float>(r);
    std::copy(row, row + width_, edt_cells_.data() + static_cast<std::size_t>(r) * width_);
  }
  clearance_.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    clearance_[i] = static_cast<std::uint8_t>(std::min(255.0f, std::floor(4.0f * edt_cells_[i])));
  }
  bit_words_ = (width_ + 63) / 64;
  obstacle_bits_.assign(static_cast<std::size_t>(bit_words_) * 8 * ((height_ + 7) / 8), 0);
  for (int r = 0; r < height_; ++r) {
    for (int c = 0; c < width_; ++c) {
      if (occupied_[static_cast<std::size_t>(r) * width_ + c]) {
        obstacle_bits_[(static_cast<std::size_t>(r >> 3) * bit_words_ + c / 64) * 8 + (r & 7)] |=
            std::uint64_t{1} << (c % 64);
      }
    }
  }
}

}  // namespace gtos
