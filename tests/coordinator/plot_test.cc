#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "common/core/error.h"
#include "common/viz/plot.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

TEST(PlotTest, NiceTicksAreRoundSteps) {
  EXPECT_EQ(NiceTicks(0.0, 10.0, 5), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(NiceTicks(-1.0, 1.0, 4), (std::vector<double>{-1.0, -0.5, 0.0, 0.5, 1.0}));
  EXPECT_EQ(NiceTicks(3.0, 97.0, 6), (std::vector<double>{20, 40, 60, 80}));
  const std::vector<double> t = NiceTicks(0.18, 0.24, 6);  // step 0.01
  ASSERT_EQ(t.size(), 7u);
  EXPECT_NEAR(t.front(), 0.18, 1e-12);
  EXPECT_NEAR(t.back(), 0.24, 1e-12);
  // 0.18..0.32: step 0.02 (8 ticks) is nearer 6 than 0.05 (3 ticks).
  EXPECT_EQ(NiceTicks(0.18, 0.32, 6).size(), 8u);
  EXPECT_TRUE(NiceTicks(1.0, 1.0).empty());
}

TEST(PlotTest, RangesPadTheDataAndHonourFixedRanges) {
  Plot p("t", "x (m)", "y (s)");
  p.Scatter("a", {0.0, 10.0}, {1.0, 3.0}, Rgb{255, 0, 0});
  double xl, xh, yl, yh;
  p.Ranges(&xl, &xh, &yl, &yh);
  EXPECT_DOUBLE_EQ(xl, -0.5);
  EXPECT_DOUBLE_EQ(xh, 10.5);
  EXPECT_DOUBLE_EQ(yl, 0.9);
  EXPECT_DOUBLE_EQ(yh, 3.1);
  p.SetYRange(0.0, 1.0);
  p.Ranges(&xl, &xh, &yl, &yh);
  EXPECT_EQ(yl, 0.0);
  EXPECT_EQ(yh, 1.0);
  EXPECT_THROW(p.SetXRange(1.0, 1.0), Error);
}

TEST(PlotTest, SavesTiledPanelsWithTheSeriesColours) {
  const auto dir = testing::MakeTempDir("plot");
  Plot a("A", "generation", "f_agg (m)");
  a.Line("mean", {0, 1, 2}, {0, 1, 4}, Rgb{0, 0, 255});
  Plot b("B", "f_agg (m)", "f_res (s)");
  b.Scatter("P_all", {0, 1}, {0, 1}, Rgb{255, 0, 0}, 6);
  SavePlots(dir / "fig.png", {a, b, a}, 2, 400, 300);
  const cv::Mat img = cv::imread((dir / "fig.png").string());
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 800);
  EXPECT_EQ(img.rows, 600);
  int blue = 0, red = 0;
  for (int r = 0; r < img.rows; ++r) {
    for (int c = 0; c < img.cols; ++c) {
      const cv::Vec3b px = img.at<cv::Vec3b>(r, c);
      if (px[0] == 255 && px[1] == 0 && px[2] == 0) ++blue;
      if (px[0] == 0 && px[1] == 0 && px[2] == 255) ++red;
    }
  }
  EXPECT_GT(blue, 100);
  EXPECT_GT(red, 50);
  EXPECT_THROW(SavePlots(dir / "no_such_dir" / "fig.png", {a}), Error);
}

}  // namespace
}  // namespace gtos
