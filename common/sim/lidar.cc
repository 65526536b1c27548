#include "common/sim/lidar.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <string>

#include "common/core/angles.h"
#include "common/core/error.h"

namespace gtos {

void LidarConfig::Validate() const {
  if (beams < 2 || beams > 100000) throw Error("lidar: 'beams' must be in [2, 100000]");
  if (!(fov > 0.0 && fov <= kTwoPi)) throw Error("lidar: 'fov' must be in (0, 2pi]");
  if (!(max_range > 0.0)) throw Error("lidar: 'max_range' must be > 0");
  if (!(noise_std >= 0.0)) throw Error("lidar: 'noise_std' must be >= 0");
}

Lidar::Lidar(const LidarConfig& config) : config_(config) {
  config_.Validate();
  const int n = config_.beams;
  angles_.resize(n);
  cos_.resize(n);
  sin_.resize(n);
  cosd_.resize(n);
  sind_.resize(n);
  const double inc = config_.fov / (n - 1);
  for (int i = 0; i < n; ++i) {
    angles_[i] = -config_.fov / 2.0 + i * inc;
    cosd_[i] = std::cos(angles_[i]);
    sind_[i] = std::sin(angles_[i]);
    cos_[i] = static_cast<float>(cosd_[i]);
    sin_[i] = static_cast<float>(sind_[i]);
  }
}

void Lidar::ScanMap(const OccupancyMap& map, double x, double y, double yaw,
                    std::span<float> ranges) const {
  GTOS_CHECK(static_cast<int>(ranges.size()) == config_.beams, "range buffer size");
  constexpr int W = 32;
  double gx0, gy0;
  map.WorldToGrid(x, y, &gx0, &gy0);
  const double rel = yaw - map.origin_yaw();
  const float c = static_cast<float>(std::cos(rel)), s = static_cast<float>(std::sin(rel));
  const float ox = static_cast<float>(gx0), oy = static_cast<float>(gy0);
  const float wf = static_cast<float>(map.width()), hf = static_cast<float>(map.height());
  const int width = map.width();
  const int sentinel = static_cast<int>(map.sentinel_index());
  const float* edt = map.edt_cells();
  const float max_cells = static_cast<float>(config_.max_range * map.inv_resolution());
  const float res = static_cast<float>(map.resolution());
  const float max_range = static_cast<float>(config_.max_range);
  const int n = config_.beams;

  alignas(64) float px[W], py[W], dx[W], dy[W], tot[W];
  int beam[W];
  int next = 0, active = 0;
  auto load = [&](int l) {
    if (next < n) {
      const int b = next++;
      beam[l] = b;
      dx[l] = c * cos_[b] - s * sin_[b];
      dy[l] = s * cos_[b] + c * sin_[b];
      px[l] = ox;
      py[l] = oy;
      tot[l] = 0.0f;
      ++active;
    } else {
      beam[l] = -1;
      px[l] = -1.0f;  // outside: reads the sentinel, stays "done"
      py[l] = -1.0f;
      dx[l] = dy[l] = tot[l] = 0.0f;
    }
  };
  for (int l = 0; l < W; ++l) load(l);
  alignas(64) float d[W];
  alignas(64) std::uint8_t done[W];
  while (active > 0) {
    // Gather (vectorizes to masked gathers with -march=native), then advance.
    for (int l = 0; l < W; ++l) {
      const float fx = px[l], fy = py[l];
      const bool inside = (fx >= 0.0f) & (fy >= 0.0f) & (fx < wf) & (fy < hf);
      const int idx = inside ? static_cast<int>(fy) * width + static_cast<int>(fx) : sentinel;
      d[l] = edt[idx];
    }
    for (int l = 0; l < W; ++l) {
      const float t = tot[l] + d[l];
      px[l] += d[l] * dx[l];
      py[l] += d[l] * dy[l];
      tot[l] = t;
      done[l] = static_cast<std::uint8_t>((d[l] == 0.0f) | (t > max_cells));
    }
    std::uint64_t done_mask = 0;
    for (int l = 0; l < W; ++l) done_mask |= static_cast<std::uint64_t>(done[l]) << l;
    while (done_mask != 0) {
      const int l = std::countr_zero(done_mask);
      done_mask &= done_mask - 1;
      if (beam[l] < 0) continue;
      ranges[static_cast<std::size_t>(beam[l])] = std::min(tot[l] * res, max_range);
      --active;
      load(l);
    }
  }
}

void Lidar::ScanMapNaive(const OccupancyMap& map, double x, double y, double yaw,
                         std::span<float> ranges, double step_cells) const {
  GTOS_CHECK(static_cast<int>(ranges.size()) == config_.beams, "range buffer size");
  const double step = step_cells * map.resolution();
  for (int i = 0; i < config_.beams; ++i) {
    const double a = yaw + angles_[i];
    const double ca = std::cos(a), sa = std::sin(a);
    double r = 0.0;
    while (r < config_.max_range && !map.OccupiedAt(x + r * ca, y + r * sa)) r += step;
    ranges[i] = static_cast<float>(std::min(r, config_.max_range));
  }
}

namespace {

// Distance along the ray (origin o, unit direction u) to the box, or +inf; slab method in the
// box frame (cb, sb: cos and sin of the box yaw). Returns inf when the origin is inside the box.
double RayBox(double ox, double oy, double ux, double uy, const OrientedBox& b, double cb, double sb) {
  const double rx = ox - b.x, ry = oy - b.y;
  const double lx = cb * rx + sb * ry, ly = -sb * rx + cb * ry;  // origin in the box frame
  const double dx = cb * ux + sb * uy, dy = -sb * ux + cb * uy;
  const double hx = 0.5 * b.length, hy = 0.5 * b.width;
  double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
  const double o[2] = {lx, ly}, d[2] = {dx, dy}, hh[2] = {hx, hy};
  for (int k = 0; k < 2; ++k) {
    if (std::fabs(d[k]) < 1e-15) {
      if (o[k] < -hh[k] || o[k] > hh[k]) return std::numeric_limits<double>::infinity();
    } else {
      double a = (-hh[k] - o[k]) / d[k], c = (hh[k] - o[k]) / d[k];
      if (a > c) std::swap(a, c);
      t0 = std::max(t0, a);
      t1 = std::min(t1, c);
    }
  }
  if (t0 > t1 || t1 < 0.0 || t0 < 0.0) return std::numeric_limits<double>::infinity();
  return t0;
}

}  // namespace

void Lidar::CastBoxes(double x, double y, double yaw, std::span<const OrientedBox> boxes,
                      std::span<float> ranges) const {
  const int n = config_.beams;
  const double inc = config_.fov / (n - 1);
  for (const OrientedBox& b : boxes) {
    // Angular span of the corners relative to the beam fan, around the direction to the centre.
    const double cb = std::cos(b.yaw), sb = std::sin(b.yaw);
    const double center_angle = WrapToPi(std::atan2(b.y - y, b.x - x) - yaw);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int k = 0; k < 4; ++k) {
      const double ex = (k & 1 ? 0.5 : -0.5) * b.length, ey = (k & 2 ? 0.5 : -0.5) * b.width;
      const double cx = b.x + cb * ex - sb * ey, cy = b.y + sb * ex + cb * ey;
      const double a = WrapToPi(std::atan2(cy - y, cx - x) - yaw - center_angle);
      lo = std::min(lo, a);
      hi = std::max(hi, a);
    }
    if (hi - lo >= kPi) continue;  // origin inside or on the box: nothing meaningful to cast
    lo += center_angle;
    hi += center_angle;
    const int i0 = std::max(0, static_cast<int>(std::floor((lo + config_.fov / 2.0) / inc)));
    const int i1 = std::min(n - 1, static_cast<int>(std::ceil((hi + config_.fov / 2.0) / inc)));
    const double cy = std::cos(yaw), sy = std::sin(yaw);
    for (int i = i0; i <= i1; ++i) {
      const double ca = cosd_[i], sa = sind_[i];
      const double t = RayBox(x, y, cy * ca - sy * sa, sy * ca + cy * sa, b, cb, sb);
      if (t < ranges[i]) ranges[i] = static_cast<float>(t);
    }
  }
}

void Lidar::AddNoise(std::uint64_t seed, std::span<float> ranges) const {
  if (config_.noise_std == 0.0) return;
  const float sigma = static_cast<float>(config_.noise_std);
  const float max_range = static_cast<float>(config_.max_range);
  const std::size_t n = ranges.size();
  float* r = ranges.data();
  for (std::size_t i = 0; i < n; ++i) {
    const auto u = static_cast<std::uint32_t>(Mix64(seed + 0xD1B54A32D192ED03ULL * i) >> 32);
    r[i] = std::clamp(r[i] + sigma * Rng::NormalFromBits(u), 0.0f, max_range);
  }
}

void ScanGymReplica(const OccupancyMap& map, double x, double y, double yaw, int beams, double fov,
                    double max_range, std::span<double> ranges) {
  constexpr int kThetaDis = 2000;
  constexpr double kEps = 0.0001;
  static const auto tables = [] {
    std::vector<double> sines(kThetaDis), cosines(kThetaDis);
    const double step = kTwoPi / (kThetaDis - 1);  // np.linspace(0, 2pi, 2000)
    for (int i = 0; i < kThetaDis; ++i) {
      const double t = i == kThetaDis - 1 ? kTwoPi : i * step;
      sines[i] = std::sin(t);
      cosines[i] = std::cos(t);
    }
    return std::make_pair(sines, cosines);
  }();
  const double res = map.resolution();
  const double oc = std::cos(map.origin_yaw()), os = std::sin(map.origin_yaw());
  const double wlim = map.width() * res, hlim = map.height() * res;
  auto dist = [&](double px, double py) {
    const double xt = px - map.origin_x(), yt = py - map.origin_y();
    const double xr = xt * oc + yt * os, yr = -xt * os + yt * oc;
    std::int64_t idx;
    if (xr < 0 || xr >= wlim || yr < 0 || yr >= hlim) {
      idx = map.sentinel_index() - 1;  // the gym's dt[-1, -1]
    } else {
      idx = static_cast<std::int64_t>(yr / res) * map.width() + static_cast<std::int64_t>(xr / res);
    }
    return res * static_cast<double>(map.DistanceCells(idx));
  };
  const double inc = kThetaDis * (fov / (beams - 1)) / kTwoPi;
  double q = kThetaDis * (yaw - fov / 2.0) / kTwoPi;
  q = std::fmod(q, static_cast<double>(kThetaDis));
  while (q < 0) q += kThetaDis;
  for (int i = 0; i < beams; ++i) {
    const int ti = static_cast<int>(q);
    const double s = tables.first[ti], c = tables.second[ti];
    double px = x, py = y;
    double d = dist(px, py);
    double total = d;
    while (d > kEps && total <= max_range) {
      px += d * c;
      py += d * s;
      d = dist(px, py);
      total += d;
    }
    ranges[i] = std::min(total, max_range);
    q += inc;
    while (q >= kThetaDis) q -= kThetaDis;
  }
}

}  // namespace gtos
