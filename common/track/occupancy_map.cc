#include "common/track/occupancy_map.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <mutex>

#include <yaml-cpp/yaml.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/core/error.h"
#include "common/core/file.h"
#include "common/core/strict_yaml.h"

namespace gtos {
namespace {

double Required(const YAML::Node& root, const std::string& key, const std::string& file) {
  const YAML::Node node = root[key];
  if (!node) throw Error(file + ": missing key '" + key + "' (a ROS map_server YAML needs it)");
  if (!node.IsScalar()) throw Error(file + ": key '" + key + "' must be a number");
  return yaml::Number(node, file + ": key '" + key + "'");
}

std::uint32_t BigEndian32(const std::string& b, std::size_t at) {
  return (static_cast<std::uint32_t>(static_cast<unsigned char>(b[at])) << 24) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 1])) << 16) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 2])) << 8) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 3]));
}

std::uint32_t Crc32(const char* p, std::size_t n) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ static_cast<unsigned char>(p[i])) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

// The chunks of a PNG: each inside the file with a correct CRC, IHDR first, IEND last. A PNG
// that passes still may hold a broken zlib stream (the decoder says so).
void CheckPngChunks(const std::string& b, const std::string& file) {
  std::size_t at = 8;
  bool first = true;
  for (;;) {
    if (b.size() - at < 12) throw Error(file + ": truncated PNG (no IEND chunk; the file was cut short)");
    const std::uint32_t len = BigEndian32(b, at);
    const std::string type = b.substr(at + 4, 4);
    if (len > b.size() - at - 12) {
      throw Error(file + ": truncated PNG (chunk '" + yaml::Quote(type) + "' runs past the end of the file)");
    }
    if (first && type != "IHDR") throw Error(file + ": not a valid PNG (no IHDR chunk first)");
    if (Crc32(b.data() + at + 4, 4 + len) != BigEndian32(b, at + 8 + len)) {
      throw Error(file + ": corrupt PNG (CRC of chunk '" + yaml::Quote(type) + "' does not match)");
    }
    first = false;
    at += 12 + len;
    if (type == "IEND") return;
  }
}

// Decodes with the decoder's own complaints (libpng prints "libpng error: ..." on stderr before
// OpenCV returns an empty image) kept off stderr: the error GTOS reports is one line of its own.
cv::Mat DecodeQuietly(const std::string& bytes) {
  static std::mutex mu;
  std::lock_guard<std::mutex> lock(mu);
  std::fflush(stderr);
  const int saved = ::dup(STDERR_FILENO);
  const int devnull = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (saved >= 0 && devnull >= 0) ::dup2(devnull, STDERR_FILENO);
  cv::Mat raw;
  try {
    raw = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data())),
                       cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    raw.release();
  }
  if (saved >= 0 && devnull >= 0) ::dup2(saved, STDERR_FILENO);
  if (saved >= 0) ::close(saved);
  if (devnull >= 0) ::close(devnull);
  return raw;
}

// Width and height from a PNG's IHDR or a PNM (PGM/PPM) header, read before anything is
// decoded; every other format is refused.
void ImageSize(const std::string& b, const std::string& file, std::uint64_t* w, std::uint64_t* h) {
  static const char kPng[8] = {'\x89', 'P', 'N', 'G', '\r', '\n', '\x1a', '\n'};
  if (b.size() >= 24 && b.compare(0, 8, kPng, 8) == 0) {
    if (b.compare(12, 4, "IHDR") != 0) throw Error(file + ": not a valid PNG (no IHDR chunk first)");
    *w = BigEndian32(b, 16);
    *h = BigEndian32(b, 20);
    if (*w >= 2 && *h >= 2 && *w <= kMaxMapSide && *h <= kMaxMapSide && *w * *h <= kMaxMapPixels) CheckPngChunks(b, file);
    return;
  }
  if (b.size() >= 2 && b[0] == 'P' && (b[1] == '2' || b[1] == '3' || b[1] == '5' || b[1] == '6')) {
    std::size_t i = 2;
    std::uint64_t v[2] = {0, 0};
    for (std::uint64_t& x : v) {
      for (;;) {  // whitespace and '#' comments
        while (i < b.size() && std::isspace(static_cast<unsigned char>(b[i]))) ++i;
        if (i < b.size() && b[i] == '#') {
          while (i < b.size() && b[i] != '\n') ++i;
          continue;
        }
        break;
      }
      const std::size_t start = i;
      while (i < b.size() && i - start < 10 && std::isdigit(static_cast<unsigned char>(b[i]))) x = x * 10 + (b[i++] - '0');
      if (i == start || i - start >= 10) throw Error(file + ": not a valid PGM/PPM header (width and height expected)");
    }
    *w = v[0];
    *h = v[1];
    return;
  }
  throw Error(file + ": not a PNG or PGM image (the map image must be PNG or PGM)");
}

}  // namespace

MapMetadata ReadMapYaml(const std::filesystem::path& yaml_path) {
  const std::string file = yaml_path.string();
  std::error_code ec;
  if (!std::filesystem::exists(yaml_path, ec)) {
    throw Error(file + ": map YAML not found (check the track folder)");
  }
  // Strict YAML (common/core/strict_yaml.h): a regular file, one document, unique plain keys.
  const yaml::Document doc = yaml::Load(yaml_path, "map YAML");
  const YAML::Node& root = doc.root;
  if (!root.IsMap()) throw Error(file + ": expected a YAML mapping with image, resolution, origin, ...");

  MapMetadata m;
  m.yaml_path = yaml_path;
  const YAML::Node image = root["image"];
  if (!image || !image.IsScalar() || image.Scalar().empty()) {
    throw Error(file + ": missing key 'image' (the map image file, relative to the YAML)");
  }
  // The image is a file of the track folder: tracks travel to every worker as assets, and a
  // map naming /dev/zero or ../../secret must not make a worker read it.
  const std::string img = image.Scalar();
  bool confined = img.front() != '/' && img.find('\\') == std::string::npos;
  for (std::size_t at = 0; confined && at <= img.size();) {
    const std::size_t next = std::min(img.find('/', at), img.size());
    const std::string part = img.substr(at, next - at);
    confined = !part.empty() && part != "." && part != "..";
    for (char ch : part) confined = confined && static_cast<unsigned char>(ch) >= 0x20 && ch != 0x7F;
    at = next + 1;
  }
  if (!confined) {
    throw Error(file + ": 'image' = '" + yaml::Quote(img) +
                "' must name a file in the map's folder (a relative path without '..')");
  }
  m.image_path = yaml_path.parent_path() / img;

  m.resolution = Required(root, "resolution", file);
  if (!(m.resolution >= 1e-4 && m.resolution <= 100.0)) {
    throw Error(file + ": 'resolution' must be a positive number of metres per pixel in [0.0001, 100]");
  }
  const YAML::Node origin = root["origin"];
  if (!origin) throw Error(file + ": missing key 'origin' ([x, y, yaw] of the lower-left pixel)");
  if (!origin.IsSequence() || origin.size() != 3) {
    throw Error(file + ": 'origin' must be a list of three numbers [x, y, yaw]");
  }
  try {
    m.origin_x = yaml::Number(origin[0], file + ": 'origin'");
    m.origin_y = yaml::Number(origin[1], file + ": 'origin'");
    m.origin_yaw = yaml::Number(origin[2], file + ": 'origin'");
  } catch (const Error&) {
    throw Error(file + ": 'origin' must be a list of three finite numbers [x, y, yaw]");
  }
  if (!(std::fabs(m.origin_x) <= 1e6 && std::fabs(m.origin_y) <= 1e6 && std::fabs(m.origin_yaw) <= 1e3)) {
    throw Error(file + ": 'origin' values must be finite (|x|, |y| <= 1e6 m, |yaw| <= 1000 rad)");
  }
  const double negate = Required(root, "negate", file);
  if (negate != 0.0 && negate != 1.0) throw Error(file + ": 'negate' must be 0 or 1");
  m.negate = negate == 1.0;
  m.occupied_thresh = Required(root, "occupied_thresh", file);
  m.free_thresh = Required(root, "free_thresh", file);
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
  if (!std::filesystem::exists(m.image_path, ec)) {
    throw Error(img_file + ": map image not found (named by 'image' in " + yaml_path.string() + ")");
  }
  // The size is checked from the header before decoding: a small file can declare a huge image.
  const std::string bytes = ReadRegularFile(m.image_path, "map image", std::size_t{256} << 20);
  std::uint64_t w = 0, h = 0;
  ImageSize(bytes, img_file, &w, &h);
  if (w < 2 || h < 2) throw Error(img_file + ": map image is too small");
  if (w > kMaxMapSide || h > kMaxMapSide || w * h > kMaxMapPixels) {
    throw Error(img_file + ": map image is " + std::to_string(w) + " x " + std::to_string(h) + " pixels, more than the " +
                std::to_string(kMaxMapPixels) + " (" + std::to_string(kMaxMapSide) +
                " a side) a map may have; downscale it and raise 'resolution'");
  }
  cv::Mat raw = DecodeQuietly(bytes);
  if (raw.empty()) throw Error(img_file + ": cannot decode the map image (expected PNG/PGM)");
  if (static_cast<std::uint64_t>(raw.cols) != w || static_cast<std::uint64_t>(raw.rows) != h) {
    throw Error(img_file + ": cannot decode the map image (its header says " + std::to_string(w) + " x " +
                std::to_string(h) + ")");
  }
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
