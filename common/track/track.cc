#include "common/track/track.h"

#include <algorithm>
#include <cmath>

#include "common/core/csv.h"
#include "common/core/error.h"

namespace gtos {
namespace fs = std::filesystem;

double RaceLine::SpeedAt(double s_query) const {
  const double s_w = line.Wrap(s_query);
  const int i = line.SegmentAt(s_w);
  const int j = (i + 1) % line.size();
  const double s0 = line.s()[i];
  const double s1 = j == 0 ? line.length() : line.s()[j];
  const double t = (s_w - s0) / (s1 - s0);
  return vx[i] + t * (vx[j] - vx[i]);
}

TrackFiles FindTrackFiles(const fs::path& dir_in) {
  std::error_code ec;
  if (!fs::is_directory(dir_in, ec)) {
    throw Error(dir_in.string() + ": track folder not found (pass a folder holding <Name>_map.yaml)");
  }
  fs::path dir = fs::canonical(dir_in, ec);
  if (ec) dir = dir_in;
  TrackFiles f;
  f.dir = dir;
  std::string name = dir.filename().string();
  if (fs::is_regular_file(dir / (name + "_map.yaml"), ec)) {
    f.name = name;
  } else {
    std::vector<fs::path> yamls;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string fn = e.path().filename().string();
      if (fn.size() > 9 && fn.ends_with("_map.yaml")) yamls.push_back(e.path());
    }
    if (yamls.size() != 1) {
      throw Error(dir.string() + ": expected one <Name>_map.yaml in the track folder, found " +
                  std::to_string(yamls.size()));
    }
    const std::string fn = yamls[0].filename().string();
    f.name = fn.substr(0, fn.size() - 9);
  }
  f.map_yaml = dir / (f.name + "_map.yaml");
  f.centerline_csv = dir / (f.name + "_centerline.csv");
  f.raceline_csv = dir / (f.name + "_raceline.csv");
  if (!fs::exists(f.centerline_csv, ec)) {
    throw Error(f.centerline_csv.string() +
                ": centerline not found (x_m, y_m, w_tr_right_m, w_tr_left_m per row)");
  }
  return f;
}

Centerline ReadCenterlineCsv(const fs::path& path) {
  CsvOptions opt;
  opt.delimiter = ',';
  opt.expected_columns = 4;
  NumericTable t = ReadNumericCsv(path, opt);
  std::vector<double> x, y;
  Centerline c;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    x.push_back(t.at(r, 0));
    y.push_back(t.at(r, 1));
    const double wr = t.at(r, 2), wl = t.at(r, 3);
    if (!(wr >= 0.0) || !(wl >= 0.0)) {
      throw Error(path.string() + ":" + std::to_string(t.line_numbers[r]) +
                  ": track widths must be non-negative");
    }
    c.w_right.push_back(wr);
    c.w_left.push_back(wl);
  }
  const std::string what = path.string();
  c.line = ClosedPolyline(std::move(x), std::move(y), what.c_str());
  c.w_right.resize(c.line.size());
  c.w_left.resize(c.line.size());
  return c;
}

RaceLine ReadRaceLineCsv(const fs::path& path) {
  CsvOptions opt;
  opt.delimiter = ';';
  opt.expected_columns = 7;
  NumericTable t = ReadNumericCsv(path, opt);
  RaceLine rl;
  rl.path = path;
  std::vector<double> x, y;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    if (r > 0 && !(t.at(r, 0) > t.at(r - 1, 0))) {
      throw Error(path.string() + ":" + std::to_string(t.line_numbers[r]) +
                  ": s_m must increase strictly along the race line");
    }
    if (t.at(r, 5) < 0.0) {
      throw Error(path.string() + ":" + std::to_string(t.line_numbers[r]) +
                  ": vx_mps must be non-negative");
    }
    rl.s.push_back(t.at(r, 0));
    x.push_back(t.at(r, 1));
    y.push_back(t.at(r, 2));
    rl.psi.push_back(t.at(r, 3));
    rl.kappa.push_back(t.at(r, 4));
    rl.vx.push_back(t.at(r, 5));
    rl.ax.push_back(t.at(r, 6));
  }
  const std::string what = path.string();
  rl.line = ClosedPolyline(std::move(x), std::move(y), what.c_str());
  const std::size_t n = static_cast<std::size_t>(rl.line.size());  // closing duplicate dropped
  rl.s.resize(n);
  rl.psi.resize(n);
  rl.kappa.resize(n);
  rl.vx.resize(n);
  rl.ax.resize(n);
  return rl;
}

TrackModel TrackModel::Load(const fs::path& dir, const TrackOptions& options) {
  TrackFiles files = FindTrackFiles(dir);
  OccupancyMap map = OccupancyMap::Load(files.map_yaml, options.binarization);
  Centerline center = ReadCenterlineCsv(files.centerline_csv);
  std::optional<RaceLine> rl;
  std::error_code ec;
  // A race line that exists is read, whatever it is: a FIFO or a folder in its place is an error
  // (reading refuses it), not a track without a race line.
  if (fs::exists(files.raceline_csv, ec)) rl = ReadRaceLineCsv(files.raceline_csv);
  TrackModel t = FromParts(files.name, std::move(map), std::move(center), std::move(rl));
  t.files_ = files;
  return t;
}

TrackModel TrackModel::FromParts(std::string name, OccupancyMap map, Centerline centerline,
                                 std::optional<RaceLine> raceline) {
  TrackModel t;
  t.name_ = std::move(name);
  t.files_.name = t.name_;
  t.map_ = std::move(map);
  t.centerline_ = std::move(centerline);
  t.raceline_ = std::move(raceline);
  t.Validate();
  return t;
}

void TrackModel::SetRaceLine(RaceLine raceline) {
  std::optional<RaceLine> old = std::move(raceline_);
  raceline_ = std::move(raceline);
  try {
    Validate();
  } catch (...) {
    raceline_ = std::move(old);
    throw;
  }
}

void TrackModel::PoseAt(double s, double* x, double* y, double* yaw) const {
  reference().PointAt(s, x, y);
  *yaw = reference().HeadingAt(s);
}

void TrackModel::Validate() {
  const std::string where = files_.centerline_csv.empty() ? name_ : files_.centerline_csv.string();
  const int w = map_.width(), h = map_.height();
  const auto& cx = centerline_.line.x();
  const auto& cy = centerline_.line.y();
  const std::int64_t start = map_.CellIndex(cx[0], cy[0]);
  if (start == map_.sentinel_index()) {
    throw Error(where + ": the first centerline point (" + std::to_string(cx[0]) + ", " +
                std::to_string(cy[0]) + ") lies outside the map image (check the map origin)");
  }
  if (map_.Occupied(start)) {
    throw Error(where + ": the first centerline point lies in a wall of the map (check the "
                "map origin and resolution)");
  }
  // 4-connected flood fill of free cells from the first centerline point.
  corridor_.assign(static_cast<std::size_t>(w) * h, 0);
  std::vector<std::int64_t> stack{start};
  corridor_[start] = 1;
  bool touches_border = false;
  while (!stack.empty()) {
    const std::int64_t i = stack.back();
    stack.pop_back();
    const int r = static_cast<int>(i / w), c = static_cast<int>(i % w);
    if (r == 0 || c == 0 || r == h - 1 || c == w - 1) touches_border = true;
    const std::int64_t nb[4] = {c > 0 ? i - 1 : -1, c < w - 1 ? i + 1 : -1, r > 0 ? i - w : -1,
                                r < h - 1 ? i + w : -1};
    for (std::int64_t j : nb) {
      if (j >= 0 && !corridor_[j] && !map_.Occupied(j)) {
        corridor_[j] = 1;
        stack.push_back(j);
      }
    }
  }
  if (touches_border) {
    throw Error(map_.metadata().image_path.string() +
                ": the free region around the centerline reaches the image border, so the track "
                "is not enclosed by walls (close the gap in the boundary lines)");
  }
  for (int i = 0; i < centerline_.line.size(); ++i) {
    if (!InCorridor(cx[i], cy[i])) {
      throw Error(where + ": centerline point " + std::to_string(i) + " (" + std::to_string(cx[i]) +
                  ", " + std::to_string(cy[i]) + ") lies outside the drivable corridor");
    }
  }
  if (raceline_) {
    const std::string rwhere = raceline_->path.empty() ? name_ : raceline_->path.string();
    const auto& rx = raceline_->line.x();
    const auto& ry = raceline_->line.y();
    for (int i = 0; i < raceline_->line.size(); ++i) {
      if (!InCorridor(rx[i], ry[i])) {
        throw Error(rwhere + ": race line point " + std::to_string(i) + " (" +
                    std::to_string(rx[i]) + ", " + std::to_string(ry[i]) +
                    ") lies outside the drivable corridor");
      }
    }
  }
}

}  // namespace gtos
