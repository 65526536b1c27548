#include "common/viz/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/core/error.h"
#include "common/io/atomic_file.h"

namespace gtos {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kBlack(0, 0, 0), kGrid(225, 225, 225), kAxis(60, 60, 60);

cv::Scalar Bgr(Rgb c) { return cv::Scalar(c.b, c.g, c.r); }

std::string TickText(double v, double step) {
  char buf[32];
  if (std::abs(v) < 0.5 * step) v = 0.0;  // no "-0" or 1e-17
  const double a = std::abs(step);
  if (a >= 1e5 || a < 1e-3) {
    std::snprintf(buf, sizeof(buf), "%.2g", v);
  } else {
    const int decimals = a >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(a) - 1e-9));
    std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  }
  return buf;
}

int TextWidth(const std::string& s, double scale, int thick = 1) {
  int base = 0;
  return cv::getTextSize(s, kFont, scale, thick, &base).width;
}

void DrawPanel(cv::Mat& img, const Plot& p) {
  const int w = img.cols, h = img.rows;
  const int left = 80, right = 20, top = 40, bottom = 60;
  const cv::Rect area(left, top, w - left - right, h - top - bottom);
  double xl, xh, yl, yh;
  p.Ranges(&xl, &xh, &yl, &yh);
  auto px = [&](double x) { return area.x + (x - xl) / (xh - xl) * area.width; };
  auto py = [&](double y) { return area.y + area.height - (y - yl) / (yh - yl) * area.height; };
  auto pt = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround(px(x))), static_cast<int>(std::lround(py(y))));
  };

  // Grid, ticks and their labels.
  const std::vector<double> xt = NiceTicks(xl, xh), yt = NiceTicks(yl, yh);
  const double xs = xt.size() > 1 ? xt[1] - xt[0] : 1.0, ys = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  for (double x : xt) {
    const cv::Point a = pt(x, yl), b = pt(x, yh);
    cv::line(img, a, b, kGrid, 1);
    cv::line(img, a, a + cv::Point(0, 5), kAxis, 1);
    const std::string t = TickText(x, xs);
    cv::putText(img, t, a + cv::Point(-TextWidth(t, 0.45) / 2, 20), kFont, 0.45, kBlack, 1, cv::LINE_AA);
  }
  for (double y : yt) {
    const cv::Point a = pt(xl, y), b = pt(xh, y);
    cv::line(img, a, b, kGrid, 1);
    cv::line(img, a, a - cv::Point(5, 0), kAxis, 1);
    const std::string t = TickText(y, ys);
    cv::putText(img, t, a + cv::Point(-TextWidth(t, 0.45) - 8, 5), kFont, 0.45, kBlack, 1, cv::LINE_AA);
  }
  cv::rectangle(img, area, kAxis, 1);

  // Series, clipped to the axes.
  cv::Mat roi = img(area);
  const cv::Point origin(area.x, area.y);
  for (const PlotSeries& s : p.series()) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    if (s.style != SeriesStyle::kScatter) {
      for (std::size_t i = 1; i < n; ++i) {
        if (!std::isfinite(s.x[i - 1] + s.y[i - 1] + s.x[i] + s.y[i])) continue;
        cv::line(roi, pt(s.x[i - 1], s.y[i - 1]) - origin, pt(s.x[i], s.y[i]) - origin, Bgr(s.color),
                 s.thickness, cv::LINE_AA);
      }
    }
    if (s.style != SeriesStyle::kLine) {
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.x[i] + s.y[i])) continue;
        cv::circle(roi, pt(s.x[i], s.y[i]) - origin, s.marker_px, Bgr(s.color), s.hollow ? 2 : cv::FILLED,
                   cv::LINE_AA);
      }
    }
  }

  // Title, axis labels (the y label rotated).
  cv::putText(img, p.title(), cv::Point(left + (area.width - TextWidth(p.title(), 0.6, 2)) / 2, 26), kFont,
              0.6, kBlack, 2, cv::LINE_AA);
  cv::putText(img, p.x_label(), cv::Point(left + (area.width - TextWidth(p.x_label(), 0.55)) / 2, h - 15),
              kFont, 0.55, kBlack, 1, cv::LINE_AA);
  if (!p.y_label().empty()) {
    const int tw = TextWidth(p.y_label(), 0.55);
    cv::Mat label(28, tw + 8, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(label, p.y_label(), cv::Point(4, 20), kFont, 0.55, kBlack, 1, cv::LINE_AA);
    cv::Mat rotated;
    cv::rotate(label, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int y0 = std::max(0, top + (area.height - rotated.rows) / 2);
    const int rows = std::min(rotated.rows, h - y0);
    rotated(cv::Rect(0, 0, rotated.cols, rows)).copyTo(img(cv::Rect(4, y0, rotated.cols, rows)));
  }

  // Legend inside the axes, in the corner that covers the fewest data points.
  int widest = 0, entries = 0;
  for (const PlotSeries& s : p.series()) {
    if (s.label.empty()) continue;
    widest = std::max(widest, TextWidth(s.label, 0.45));
    ++entries;
  }
  if (entries == 0) return;
  const int box_w = widest + 52, box_h = 20 * entries + 6;
  cv::Rect best;
  long best_count = -1;
  for (int corner = 0; corner < 4; ++corner) {  // top right, top left, bottom right, bottom left
    const int bx = corner % 2 == 0 ? area.x + area.width - box_w - 4 : area.x + 4;
    const int by = corner < 2 ? area.y + 4 : area.y + area.height - box_h - 4;
    const cv::Rect box(bx, by, box_w, box_h);
    long count = 0;
    for (const PlotSeries& s : p.series()) {
      const std::size_t n = std::min(s.x.size(), s.y.size());
      for (std::size_t i = 0; i < n; ++i) {
        if (std::isfinite(s.x[i] + s.y[i]) && box.contains(pt(s.x[i], s.y[i]))) ++count;
      }
    }
    if (best_count < 0 || count < best_count) {
      best_count = count;
      best = box;
    }
  }
  cv::rectangle(img, best, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(img, best, kGrid, 1);
  int row = 0;
  const int lx = best.x + 6;
  for (const PlotSeries& s : p.series()) {
    if (s.label.empty()) continue;
    const int ly = best.y + 18 + 20 * row++;
    if (s.style == SeriesStyle::kScatter) {
      cv::circle(img, cv::Point(lx + 12, ly - 4), std::max(3, std::min(7, s.marker_px)), Bgr(s.color),
                 s.hollow ? 2 : cv::FILLED, cv::LINE_AA);
    } else {
      cv::line(img, cv::Point(lx, ly - 4), cv::Point(lx + 24, ly - 4), Bgr(s.color), s.thickness, cv::LINE_AA);
    }
    cv::putText(img, s.label, cv::Point(lx + 32, ly), kFont, 0.45, kBlack, 1, cv::LINE_AA);
  }
}

}  // namespace

Plot::Plot(std::string title, std::string x_label, std::string y_label)
    : title_(std::move(title)), x_label_(std::move(x_label)), y_label_(std::move(y_label)) {}

void Plot::Add(PlotSeries series) { series_.push_back(std::move(series)); }

void Plot::Line(const std::string& label, std::vector<double> x, std::vector<double> y, Rgb color) {
  PlotSeries s;
  s.label = label;
  s.x = std::move(x);
  s.y = std::move(y);
  s.color = color;
  s.style = SeriesStyle::kLineAndMarkers;
  Add(std::move(s));
}

void Plot::Scatter(const std::string& label, std::vector<double> x, std::vector<double> y, Rgb color,
                   int marker_px, bool hollow) {
  PlotSeries s;
  s.label = label;
  s.x = std::move(x);
  s.y = std::move(y);
  s.color = color;
  s.style = SeriesStyle::kScatter;
  s.marker_px = marker_px;
  s.hollow = hollow;
  Add(std::move(s));
}

void Plot::SetXRange(double lo, double hi) {
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi)) throw Error("plot: x range must be finite with lo < hi");
  x_fixed_ = true;
  x_lo_ = lo;
  x_hi_ = hi;
}

void Plot::SetYRange(double lo, double hi) {
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi)) throw Error("plot: y range must be finite with lo < hi");
  y_fixed_ = true;
  y_lo_ = lo;
  y_hi_ = hi;
}

void Plot::Ranges(double* x_lo, double* x_hi, double* y_lo, double* y_hi) const {
  double ax = std::numeric_limits<double>::infinity(), bx = -ax, ay = ax, by = -ax;
  for (const PlotSeries& s : series_) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i] + s.y[i])) continue;
      ax = std::min(ax, s.x[i]);
      bx = std::max(bx, s.x[i]);
      ay = std::min(ay, s.y[i]);
      by = std::max(by, s.y[i]);
    }
  }
  auto pad = [](double* lo, double* hi) {
    if (!(*lo <= *hi)) {
      *lo = 0.0;
      *hi = 1.0;
      return;
    }
    double span = *hi - *lo;
    if (span <= 1e-12 * std::max(1.0, std::abs(*hi))) span = std::max(1.0, std::abs(*hi)) * 0.2;
    const double mid = 0.5 * (*lo + *hi);
    const double half = 0.5 * span * 1.1;
    *lo = mid - half;
    *hi = mid + half;
  };
  pad(&ax, &bx);
  pad(&ay, &by);
  *x_lo = x_fixed_ ? x_lo_ : ax;
  *x_hi = x_fixed_ ? x_hi_ : bx;
  *y_lo = y_fixed_ ? y_lo_ : ay;
  *y_hi = y_fixed_ ? y_hi_ : by;
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi) || target < 1) return ticks;
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  // The round step whose tick count is closest to the target (ties: the smaller step).
  double step = mag;
  double best = 1e300;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    const double st = m * mag;
    const double count = std::floor(hi / st + 1e-9) - std::ceil(lo / st - 1e-9) + 1.0;
    const double miss = std::abs(count - target);
    if (miss < best) {
      best = miss;
      step = st;
    }
  }
  const double first = std::ceil(lo / step - 1e-9);
  for (double k = first;; k += 1.0) {
    const double v = k * step;
    if (v > hi + 1e-9 * step) break;
    ticks.push_back(v);
  }
  return ticks;
}

void SavePlots(const std::filesystem::path& path, const std::vector<Plot>& panels, int columns, int panel_w,
               int panel_h) {
  if (panels.empty() || columns < 1 || panel_w < 200 || panel_h < 150) {
    throw Error(path.string() + ": nothing to plot (need >= 1 panel, >= 1 column, panels >= 200 x 150 px)");
  }
  const int n = static_cast<int>(panels.size());
  const int cols = std::min(columns, n);
  const int rows = (n + cols - 1) / cols;
  cv::Mat img(rows * panel_h, cols * panel_w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int i = 0; i < n; ++i) {
    cv::Mat panel = img(cv::Rect((i % cols) * panel_w, (i / cols) * panel_h, panel_w, panel_h));
    DrawPanel(panel, panels[static_cast<std::size_t>(i)]);
  }
  std::vector<unsigned char> png;
  bool ok = false;
  try {
    ok = cv::imencode(".png", img, png);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw Error(path.string() + ": cannot encode the figure as PNG");
  // Temp + fsync + rename (common/io/atomic_file.h): a full disk is named, never a half figure.
  io::WriteFileAtomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace gtos
