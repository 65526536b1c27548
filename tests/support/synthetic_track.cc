#include "tests/support/synthetic_track.h"

#include <cmath>
#include <fstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace gtos::testing {

SyntheticTrackSpec UnseenNoLineSpec() {
  SyntheticTrackSpec b;
  b.name = "NoLine";
  b.clockwise = true;
  b.with_raceline = false;
  b.half_width = 0.9;
  b.resolution = 0.08;
  b.lobes = 4;
  b.wobble = 0.12;
  return b;
}

std::filesystem::path WriteSyntheticTrack(const std::filesystem::path& dir,
                                          const SyntheticTrackSpec& spec) {
  const std::filesystem::path folder = dir / spec.name;
  std::filesystem::create_directories(folder);
  // Dense centerline, then resampled at ~0.4 m.
  const int dense = 4000;
  std::vector<double> dx, dy;
  for (int i = 0; i < dense; ++i) {
    double t = 2.0 * M_PI * i / dense;
    if (spec.clockwise) t = -t;
    const double r = spec.radius * (1.0 + spec.wobble * std::sin(spec.lobes * t));
    dx.push_back(spec.aspect * r * std::cos(t));
    dy.push_back(r * std::sin(t));
  }
  // Shift so that the first point is (0, 0), as in the F1TENTH files (plus the spec's offset).
  const double sx = dx[0] - spec.offset_x, sy = dy[0] - spec.offset_y;
  for (int i = 0; i < dense; ++i) {
    dx[i] -= sx;
    dy[i] -= sy;
  }
  std::vector<double> cx, cy;
  double acc = 0.4;
  for (int i = 0; i < dense; ++i) {
    if (i > 0) acc += std::hypot(dx[i] - dx[i - 1], dy[i] - dy[i - 1]);
    if (acc >= 0.4) {
      cx.push_back(dx[i]);
      cy.push_back(dy[i]);
      acc = 0.0;
    }
  }
  const int n = static_cast<int>(cx.size());
  std::vector<double> nx(n), ny(n);
  for (int i = 0; i < n; ++i) {
    const int a = (i + n - 1) % n, b = (i + 1) % n;
    const double tx = cx[b] - cx[a], ty = cy[b] - cy[a];
    const double l = std::hypot(tx, ty);
    nx[i] = -ty / l;  // left normal
    ny[i] = tx / l;
  }
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  for (int i = 0; i < n; ++i) {
    xmin = std::min(xmin, cx[i]);
    xmax = std::max(xmax, cx[i]);
    ymin = std::min(ymin, cy[i]);
    ymax = std::max(ymax, cy[i]);
  }
  const double margin = 5.0;
  const double ox = xmin - margin, oy = ymin - margin;
  const int w = static_cast<int>(std::ceil((xmax - xmin + 2 * margin) / spec.resolution));
  const int h = static_cast<int>(std::ceil((ymax - ymin + 2 * margin) / spec.resolution));
  cv::Mat img(h, w, CV_8U, cv::Scalar(255));
  auto to_px = [&](double x, double y) {
    // Sub-pixel drawing (shift 4) at pixel centres; row 0 is the top of the image.
    const double col = (x - ox) / spec.resolution - 0.5;
    const double row = (h - 1) - ((y - oy) / spec.resolution - 0.5);
    return cv::Point(static_cast<int>(std::lround(col * 16)), static_cast<int>(std::lround(row * 16)));
  };
  for (int side = -1; side <= 1 && spec.line_px > 0.0; side += 2) {
    std::vector<cv::Point> pts;
    for (int i = 0; i < n; ++i) {
      pts.push_back(to_px(cx[i] + side * spec.half_width * nx[i], cy[i] + side * spec.half_width * ny[i]));
    }
    cv::polylines(img, pts, true, cv::Scalar(0), static_cast<int>(std::lround(spec.line_px)), cv::LINE_AA, 4);
  }
  cv::imwrite((folder / (spec.name + "_map.png")).string(), img);
  {
    std::ofstream y(folder / (spec.name + "_map.yaml"));
    y.precision(17);
    y << "image: " << spec.name << "_map.png\nresolution: " << spec.resolution << "\norigin: [" << ox
      << ", " << oy << ", " << spec.origin_yaw << "]\nnegate: 0\noccupied_thresh: 0.45\nfree_thresh: 0.196\n";
  }
  {
    std::ofstream c(folder / (spec.name + "_centerline.csv"));
    c.precision(17);
    c << "# x_m, y_m, w_tr_right_m, w_tr_left_m\n";
    const double cw = spec.csv_width >= 0.0 ? spec.csv_width : 1.1;
    for (int i = 0; i < n; ++i) c << cx[i] << ", " << cy[i] << ", " << cw << ", " << cw << "\n";
  }
  if (spec.with_raceline) {
    std::ofstream r(folder / (spec.name + "_raceline.csv"));
    r.precision(17);
    r << "# synthetic\r\n# synthetic\r\n# s_m; x_m; y_m; psi_rad; kappa_radpm; vx_mps; ax_mps2\r\n";
    double s = 0.0;
    for (int i = 0; i <= n; ++i) {
      const int k = i % n;
      if (i > 0) s += std::hypot(cx[k] - cx[i - 1], cy[k] - cy[i - 1]);
      double psi = std::atan2(cy[(k + 1) % n] - cy[(k + n - 1) % n],
                              cx[(k + 1) % n] - cx[(k + n - 1) % n]);
      if (psi < 0) psi += 2 * M_PI;
      r << s << ";" << cx[k] << ";" << cy[k] << ";" << psi << ";0;" << spec.raceline_speed << ";0\n";
    }
  }
  return folder;
}

}  // namespace gtos::testing
