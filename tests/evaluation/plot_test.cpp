#include "evalt/evaluation/plot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "test_util.hpp"

namespace evalt {
namespace {

TEST(SeriesPlot, DrawsEachValueWhereItsCategoryAndScaleSay) {
  test::TempDir dir;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  write_series_plot(dir / "mre.png", "MRE against efps", "efps", {"100", "1000", "15000"}, "MRE [%]",
                    {{"ours", {10, 20, nan}, {2, 0, 0}, false}});
  const cv::Mat img = cv::imread((dir / "mre.png").string());
  ASSERT_EQ(img.cols, 1100);
  ASSERT_EQ(img.rows, 700);
  // The panel spans x 110..1070 for categories -0.5..2.5 and y 530..60 for 0..23 (the top
  // value, 20, and 15 % above): the first point is at (270, 326), the second at (590, 121).
  const auto colour_at = [&](int x, int y) { return img.at<cv::Vec3b>(y, x); };
  EXPECT_EQ(colour_at(270, 326), cv::Vec3b(30, 30, 220));
  EXPECT_EQ(colour_at(590, 121), cv::Vec3b(30, 30, 220));
  // The error bar of the first point reaches 12 % (y 285) and 8 % (y 367); none at the third.
  EXPECT_NE(colour_at(270, 290), cv::Vec3b(255, 255, 255));
  EXPECT_NE(colour_at(270, 362), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(colour_at(910, 340), cv::Vec3b(255, 255, 255));
}

TEST(SeriesPlot, JoinsOrderedCategoriesOnly) {
  test::TempDir dir;
  const std::vector<PlotSeries> flat{{"ours", {9, 9}, {0, 0}, false}};
  write_series_plot(dir / "ordered.png", "t", "efps", {"100", "1000"}, "MRE [%]", flat);
  write_series_plot(dir / "groups.png", "t", "group", {"cruise", "landing"}, "MRE [%]", flat, false);
  const cv::Mat ordered = cv::imread((dir / "ordered.png").string()),
                groups = cv::imread((dir / "groups.png").string());
  // Categories -0.5..1.5 over x 110..1070: the points at x 350 and 830, 9 of 10.35 at y 121.
  EXPECT_EQ(ordered.at<cv::Vec3b>(121, 350), cv::Vec3b(30, 30, 220));
  EXPECT_EQ(groups.at<cv::Vec3b>(121, 350), cv::Vec3b(30, 30, 220));
  EXPECT_EQ(groups.at<cv::Vec3b>(121, 830), cv::Vec3b(30, 30, 220));
  // Halfway between them: the line, or nothing.
  EXPECT_EQ(ordered.at<cv::Vec3b>(121, 590), cv::Vec3b(30, 30, 220));
  EXPECT_EQ(groups.at<cv::Vec3b>(121, 590), cv::Vec3b(255, 255, 255));
}

TEST(SeriesPlot, StandsLabelsTooWideForTheirCategoryUpright) {
  test::TempDir dir;
  std::vector<std::string> groups;
  for (int i = 0; i < 17; ++i) groups.push_back("telemetry-dropout-" + std::to_string(i));
  std::vector<double> value(groups.size(), 1.0), spread(groups.size(), 0.0);
  write_series_plot(dir / "suite.png", "t", "group", groups, "MRE [%]", {{"ours", value, spread, false}}, false);
  const cv::Mat img = cv::imread((dir / "suite.png").string());
  int baseline = 0;
  const int widest = cv::getTextSize("telemetry-dropout-10", cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &baseline).width;
  // Upright, the labels take their length below the axis, and the rest moves down by it.
  ASSERT_EQ(img.rows, 700 + widest - 12);
  // Under the first category (x 110 + 960 / 34 = 138): ink from 6 px below the axis (y 536)
  // down to the label's length, and none in the gap to the next category's label.
  const auto ink = [&](int x, int y0, int y1) {
    int n = 0;
    for (int y = y0; y < y1; ++y) n += img.at<cv::Vec3b>(y, x)[0] < 128;
    return n;
  };
  int column_ink = 0;
  for (int x = 132; x <= 144; ++x) column_ink += ink(x, 536, 536 + widest);
  EXPECT_GT(column_ink, widest / 2);
  EXPECT_EQ(ink(152, 536, 536 + widest), 0);
}

TEST(SeriesPlot, GivesALongLegendMoreRows) {
  test::TempDir dir;
  std::vector<PlotSeries> series;
  for (int k = 0; k < 10; ++k)
    series.push_back(
        {"variant " + std::to_string(k) + " with a name long enough to fill the whole width of a legend row",
         {1},
         {0},
         false});
  write_series_plot(dir / "legend.png", "t", "efps", {"100"}, "MRE [%]", series);
  const cv::Mat img = cv::imread((dir / "legend.png").string());
  // One column of ten rows of 22 px from y 615, where four rows end at 700.
  EXPECT_EQ(img.rows, 700 + 6 * 22);
}

}  // namespace
}  // namespace evalt
