#include "common/viz/map_canvas.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/core/error.h"
#include "common/io/atomic_file.h"

namespace gtos {

struct MapCanvas::Impl {
  const TrackModel* track = nullptr;
  cv::Mat image;
  double x0 = 0, y1 = 0, scale = 1;  // world (x0, y1) is the top-left pixel; px per metre
  cv::Point ToPx(double x, double y) const {
    return cv::Point(static_cast<int>(std::lround((x - x0) * scale)),
                     static_cast<int>(std::lround((y1 - y) * scale)));
  }
};

MapCanvas::MapCanvas(const TrackModel& track, double margin_m, int target_px)
    : impl_(std::make_unique<Impl>()) {
  const auto& cx = track.centerline().line.x();
  const auto& cy = track.centerline().line.y();
  Init(track, *std::min_element(cx.begin(), cx.end()) - margin_m, *std::max_element(cx.begin(), cx.end()) + margin_m,
       *std::min_element(cy.begin(), cy.end()) - margin_m, *std::max_element(cy.begin(), cy.end()) + margin_m,
       target_px);
}

MapCanvas::MapCanvas(const TrackModel& track, double cx, double cy, double half_size_m, int target_px)
    : impl_(std::make_unique<Impl>()) {
  Init(track, cx - half_size_m, cx + half_size_m, cy - half_size_m, cy + half_size_m, target_px);
}

void MapCanvas::Init(const TrackModel& track, double xmin, double xmax, double ymin, double ymax, int target_px) {
  impl_->track = &track;
  const double span = std::max(xmax - xmin, ymax - ymin);
  impl_->scale = target_px / span;
  impl_->x0 = xmin;
  impl_->y1 = ymax;
  const int w = static_cast<int>(std::ceil((xmax - xmin) * impl_->scale));
  const int h = static_cast<int>(std::ceil((ymax - ymin) * impl_->scale)) + 60;  // room for text
  impl_->image = cv::Mat(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  // Map cells: walls dark, the corridor light grey, everything else white.
  const OccupancyMap& map = track.map();
  const auto& corridor = track.corridor();
  for (int r = 0; r < h; ++r) {
    cv::Vec3b* row = impl_->image.ptr<cv::Vec3b>(r);
    for (int c = 0; c < w; ++c) {
      const double x = impl_->x0 + (c + 0.5) / impl_->scale;
      const double y = impl_->y1 - (r + 0.5) / impl_->scale;
      const std::int64_t i = map.CellIndex(x, y);
      if (i == map.sentinel_index()) continue;
      if (map.Occupied(i)) {
        row[c] = cv::Vec3b(40, 40, 40);
      } else if (corridor[static_cast<std::size_t>(i)]) {
        row[c] = cv::Vec3b(235, 235, 235);
      }
    }
  }
}

MapCanvas::~MapCanvas() = default;

int MapCanvas::width() const { return impl_->image.cols; }
int MapCanvas::height() const { return impl_->image.rows; }
const unsigned char* MapCanvas::data() const { return impl_->image.data; }

void MapCanvas::DrawPolyline(const std::vector<double>& x, const std::vector<double>& y, Rgb color,
                             int thickness, bool closed) {
  std::vector<cv::Point> pts;
  pts.reserve(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) pts.push_back(impl_->ToPx(x[i], y[i]));
  cv::polylines(impl_->image, pts, closed, cv::Scalar(color.b, color.g, color.r), thickness, cv::LINE_AA);
}

void MapCanvas::DrawColoredPath(const std::vector<double>& x, const std::vector<double>& y,
                                const std::vector<double>& value, double vmin, double vmax,
                                const std::string& label, int thickness) {
  if (x.size() < 2) return;
  cv::Mat lut(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) lut.at<unsigned char>(0, i) = static_cast<unsigned char>(i);
  cv::Mat colors;
  cv::applyColorMap(lut, colors, cv::COLORMAP_TURBO);
  auto color_of = [&](double v) {
    const double t = vmax > vmin ? std::clamp((v - vmin) / (vmax - vmin), 0.0, 1.0) : 0.5;
    const cv::Vec3b c = colors.at<cv::Vec3b>(0, static_cast<int>(std::lround(t * 255)));
    return cv::Scalar(c[0], c[1], c[2]);
  };
  for (std::size_t i = 1; i < x.size(); ++i) {
    cv::line(impl_->image, impl_->ToPx(x[i - 1], y[i - 1]), impl_->ToPx(x[i], y[i]),
             color_of(value[i]), thickness, cv::LINE_AA);
  }
  // Colour bar in the bottom strip.
  const int bar_w = std::min(400, impl_->image.cols - 40);
  const int top = impl_->image.rows - 40;
  for (int i = 0; i < bar_w; ++i) {
    cv::line(impl_->image, cv::Point(20 + i, top), cv::Point(20 + i, top + 14),
             color_of(vmin + (vmax - vmin) * i / std::max(1, bar_w - 1)), 1);
  }
  char buf[128];
  std::snprintf(buf, sizeof(buf), "%.1f", vmin);
  cv::putText(impl_->image, buf, cv::Point(20, top + 32), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  std::snprintf(buf, sizeof(buf), "%.1f", vmax);
  cv::putText(impl_->image, buf, cv::Point(20 + bar_w - 30, top + 32), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(impl_->image, label, cv::Point(30 + bar_w, top + 13), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

void MapCanvas::DrawMarker(double x, double y, Rgb color, int radius) {
  cv::circle(impl_->image, impl_->ToPx(x, y), radius, cv::Scalar(color.b, color.g, color.r), cv::FILLED, cv::LINE_AA);
}

void MapCanvas::DrawText(const std::string& text, int row, Rgb color) {
  cv::putText(impl_->image, text, cv::Point(12, 24 + 22 * row), cv::FONT_HERSHEY_SIMPLEX, 0.6,
              cv::Scalar(color.b, color.g, color.r), 1, cv::LINE_AA);
}

void MapCanvas::DrawLegendEntry(const std::string& text, Rgb color, int row) {
  const int y = 24 + 22 * row;
  const int x = impl_->image.cols - 260;
  cv::line(impl_->image, cv::Point(x, y - 5), cv::Point(x + 30, y - 5), cv::Scalar(color.b, color.g, color.r), 3, cv::LINE_AA);
  cv::putText(impl_->image, text, cv::Point(x + 38, y), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

void MapCanvas::Save(const std::filesystem::path& path) const {
  // Encoded in memory by the extension, then temp + fsync + rename (common/io/atomic_file.h): a
  // crash never leaves a half-written picture, and a full disk is named as such.
  std::vector<unsigned char> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(path.extension().string().empty() ? std::string(".png") : path.extension().string(), impl_->image,
                      bytes);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) {
    throw Error(path.string() + ": cannot encode the picture as '" + path.extension().string() +
                "' (use a .png path)");
  }
  io::WriteFileAtomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace gtos
