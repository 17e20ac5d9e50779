#include "evalt/evaluation/plot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <opencv2/imgcodecs.hpp>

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

}  // namespace
}  // namespace evalt
