#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "common/core/error.h"
#include "common/track/track.h"
#include "tests/support/synthetic_track.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

struct Expect {
  const char* name;
  double centerline_length, raceline_length;
  int centerline_points;
};
// tracks/README.md, "Figures".
const Expect kShipped[] = {{"Spielberg", 343.32, 338.13, 864},
                           {"MoscowRaceway", 322.76, 308.98, 813},
                           {"Monza", 446.08, 439.17, 1159},
                           {"Oschersleben", 260.71, 250.29, 739}};

TEST(TrackTest, ShippedTracksLoadWithTheirPublishedFigures) {
  for (const Expect& e : kShipped) {
    const TrackModel t = TrackModel::Load(testing::TrackDir(e.name));
    EXPECT_EQ(t.name(), e.name);
    EXPECT_EQ(t.map().width(), 2000);
    EXPECT_EQ(t.centerline().line.size(), e.centerline_points) << e.name;
    EXPECT_NEAR(t.centerline().line.length(), e.centerline_length, 0.01) << e.name;
    ASSERT_TRUE(t.has_raceline());
    EXPECT_NEAR(t.raceline().line.length(), e.raceline_length, 0.01) << e.name;
    EXPECT_NEAR(t.length(), e.raceline_length, 0.01);
  }
}

// The strong check of the world->pixel transform (tracks/README): from each centerline point the
// walls along both normals are equally far (mean |left - right| of a few mm; a half-pixel shift
// or a missing y-flip raises it to 18-73 mm or worse).
double MeanWallAsymmetry(const TrackModel& t, double shift_x_cells, double shift_y_cells) {
  const auto& x = t.centerline().line.x();
  const auto& y = t.centerline().line.y();
  const int n = t.centerline().line.size();
  const double sx = shift_x_cells * t.map().resolution(), sy = shift_y_cells * t.map().resolution();
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const int a = (i + n - 1) % n, b = (i + 1) % n;
    const double tx = x[b] - x[a], ty = y[b] - y[a], l = std::hypot(tx, ty);
    const double nx = -ty / l, ny = tx / l;
    double d[2];
    for (int side = 0; side < 2; ++side) {
      const double sg = side ? -1.0 : 1.0;
      double r = 0;
      while (r < 5 && !t.map().OccupiedAt(x[i] + sg * r * nx + sx, y[i] + sg * r * ny + sy)) r += 0.004;
      d[side] = r;
    }
    sum += std::fabs(d[0] - d[1]);
  }
  return sum / n;
}

TEST(TrackTest, WallsAreSymmetricAboutTheCenterline) {
  for (const Expect& e : kShipped) {
    const TrackModel t = TrackModel::Load(testing::TrackDir(e.name));
    const double m = MeanWallAsymmetry(t, 0.0, 0.0);
    EXPECT_LT(m, 0.05) << e.name;
    // Shifting the transform by half a pixel (or forgetting the y-flip) makes it worse.
    EXPECT_LT(m, MeanWallAsymmetry(t, 0.5, 0.0) - 0.004) << e.name;
    EXPECT_LT(m, MeanWallAsymmetry(t, 0.0, 0.5) - 0.004) << e.name;
    EXPECT_LT(m, MeanWallAsymmetry(t, 0.0, -0.5) - 0.004) << e.name;
    // Points 0.8 m to either side of the centerline are inside the corridor.
    const auto& x = t.centerline().line.x();
    const auto& y = t.centerline().line.y();
    const int n = t.centerline().line.size();
    for (int i = 0; i < n; ++i) {
      const int a = (i + n - 1) % n, b = (i + 1) % n;
      const double tx = x[b] - x[a], ty = y[b] - y[a], l = std::hypot(tx, ty);
      for (double sg : {0.8, -0.8}) {
        EXPECT_TRUE(t.InCorridor(x[i] - sg * ty / l, y[i] + sg * tx / l)) << e.name << " " << i;
      }
    }
  }
}

TEST(TrackTest, CorridorExcludesTheInfieldAndFrenetWraps) {
  const TrackModel t = TrackModel::Load(testing::TrackDir("Spielberg"));
  // 3 m to the side of the centerline is beyond a wall: free on the map but not corridor.
  const auto& x = t.centerline().line.x();
  const auto& y = t.centerline().line.y();
  const double tx = x[1] - x[0], ty = y[1] - y[0], l = std::hypot(tx, ty);
  int outside = 0;
  for (double sg : {1.0, -1.0}) {
    const double px = x[0] - sg * 3.0 * ty / l, py = y[0] + sg * 3.0 * tx / l;
    if (!t.InCorridor(px, py)) ++outside;
  }
  EXPECT_EQ(outside, 2);
  // Just before the start, s is near the lap length.
  double px, py;
  t.reference().PointAt(-0.5, &px, &py);
  EXPECT_NEAR(t.reference().Project(px, py).s, t.length() - 0.5, 1e-6);
}

TEST(TrackTest, SyntheticTracksInTheSameFormatLoad) {
  const auto dir = testing::MakeTempDir("synth");
  testing::SyntheticTrackSpec spec;
  spec.name = "Loop";
  spec.origin_yaw = 0.0;
  const TrackModel a = TrackModel::Load(testing::WriteSyntheticTrack(dir, spec));
  EXPECT_TRUE(a.has_raceline());
  spec.name = "Plain";
  spec.with_raceline = false;
  spec.clockwise = true;
  const TrackModel b = TrackModel::Load(testing::WriteSyntheticTrack(dir, spec));
  EXPECT_FALSE(b.has_raceline());
  EXPECT_DOUBLE_EQ(b.length(), b.centerline().line.length());
  // A folder whose name differs from the file prefix is found by its single *_map.yaml.
  std::filesystem::rename(dir / "Plain", dir / "renamed");
  EXPECT_EQ(TrackModel::Load(dir / "renamed").name(), "Plain");
}

std::string LoadError(const std::filesystem::path& p) {
  try {
    TrackModel::Load(p);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(TrackTest, BadTrackFoldersGiveOneLineErrors) {
  const auto dir = testing::MakeTempDir("badtrack");
  testing::SyntheticTrackSpec spec;
  spec.name = "T";
  const auto folder = testing::WriteSyntheticTrack(dir, spec);
  EXPECT_NE(LoadError(dir / "nope").find("track folder not found"), std::string::npos);
  // Open boundary: a gap in both walls lets the corridor reach the image border.
  {
    const auto gap = dir / "gap";
    std::filesystem::create_directories(gap);
    testing::SyntheticTrackSpec g = spec;
    g.name = "G";
    g.line_px = 0.0;  // no walls drawn at all
    const auto f = testing::WriteSyntheticTrack(gap, g);
    EXPECT_NE(LoadError(f).find("reaches the image border"), std::string::npos) << LoadError(f);
  }
  // Too few centerline points.
  std::ofstream(folder / "T_centerline.csv") << "# x\n0, 0, 1, 1\n1, 0, 1, 1\n";
  EXPECT_NE(LoadError(folder).find("needs at least 3 distinct points"), std::string::npos);
  // Negative width.
  std::ofstream(folder / "T_centerline.csv") << "0, 0, 1, 1\n1, 0, -1, 1\n1, 1, 1, 1\n";
  EXPECT_NE(LoadError(folder).find(":2: track widths must be non-negative"), std::string::npos);
  // Missing centerline.
  std::filesystem::remove(folder / "T_centerline.csv");
  EXPECT_NE(LoadError(folder).find("centerline not found"), std::string::npos);
}

}  // namespace
}  // namespace gtos
