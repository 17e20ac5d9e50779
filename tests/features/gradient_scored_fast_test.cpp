#include "evalt/features/gradient_scored_fast.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "evalt/core/error.hpp"
#include "support/synthetic_edges.hpp"

namespace evalt {
namespace {

cv::Mat scene_image(double fill = 0.10, unsigned seed = 1) {
  return test::render(test::random_edge_scene({640, 480}, fill, seed), {640, 480});
}

TEST(GradientScoredFast, KeepsExactlyKOnNonZeroPixelsSortedByScore) {
  const cv::Mat image = scene_image();
  GradientScoredFast fast;
  std::vector<cv::Point2f> corners;
  std::vector<float> scores;
  fast.detect(image, corners, &scores);
  ASSERT_EQ(corners.size(), 150u);
  ASSERT_EQ(scores.size(), 150u);
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const int x = static_cast<int>(corners[i].x), y = static_cast<int>(corners[i].y);
    EXPECT_GT(image.at<std::uint8_t>(y, x), 0) << "corner " << i << " on the background";
    if (i > 0) {
      EXPECT_GE(scores[i - 1], scores[i]) << i;
    }
  }
}

TEST(GradientScoredFast, ScoreIsTheSobelMagnitudeAtThePoint) {
  const cv::Mat image = scene_image(0.08, 4);
  GradientScoredFast fast;
  std::vector<cv::Point2f> corners;
  std::vector<float> scores;
  fast.detect(image, corners, &scores);
  ASSERT_FALSE(corners.empty());
  cv::Mat gx, gy;
  cv::Sobel(image, gx, CV_32F, 1, 0, 3);
  cv::Sobel(image, gy, CV_32F, 0, 1, 3);
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const int x = static_cast<int>(corners[i].x), y = static_cast<int>(corners[i].y);
    EXPECT_NEAR(scores[i], std::hypot(gx.at<float>(y, x), gy.at<float>(y, x)), 1e-3) << i;
  }
}

TEST(GradientScoredFast, TheKeptAreTheBestOfAllCandidates) {
  const cv::Mat image = scene_image(0.12, 9);
  GradientScoredFast all({.max_corners = 100000});
  GradientScoredFast top({.max_corners = 150});
  std::vector<cv::Point2f> every, best;
  std::vector<float> every_score, best_score;
  all.detect(image, every, &every_score);
  top.detect(image, best, &best_score);
  ASSERT_GT(every.size(), 150u);
  ASSERT_EQ(best.size(), 150u);
  for (std::size_t i = 0; i < best.size(); ++i) {
    EXPECT_EQ(best[i], every[i]);
    EXPECT_EQ(best_score[i], every_score[i]);
  }
}

TEST(GradientScoredFast, ACornerBudgetKeepsTheBestAndComesBackToMaxCorners) {
  const cv::Mat image = scene_image(0.12, 9);
  GradientScoredFast fast;
  std::vector<cv::Point2f> every, cut;
  fast.detect(image, every);
  fast.set_corner_budget(40);
  EXPECT_EQ(fast.corner_budget(), 40);
  fast.detect(image, cut);
  ASSERT_EQ(cut.size(), 40u);
  for (std::size_t i = 0; i < cut.size(); ++i) EXPECT_EQ(cut[i], every[i]) << i;  // the best 40
  fast.set_corner_budget(0);
  EXPECT_EQ(fast.corner_budget(), 1);
  fast.set_corner_budget(1000);  // never above the config's
  EXPECT_EQ(fast.corner_budget(), 150);
  fast.detect(image, cut);
  EXPECT_EQ(cut, every);
  GradientScoredFast spaced({.max_corners = 150, .min_distance_px = 8});
  spaced.set_corner_budget(25);
  spaced.detect(image, cut);
  EXPECT_EQ(cut.size(), 25u);
}

TEST(GradientScoredFast, IdenticalAcrossRunsAndInstances) {
  const cv::Mat image = scene_image(0.15, 2);
  GradientScoredFast a, b;
  std::vector<cv::Point2f> first, second, third;
  a.detect(image, first);
  a.detect(image, second);
  b.detect(image, third);
  EXPECT_EQ(first, second);
  EXPECT_EQ(first, third);
}

TEST(GradientScoredFast, FewerCandidatesThanKAreAllKept) {
  cv::Mat image(100, 100, CV_8UC1, cv::Scalar(0));
  cv::rectangle(image, {30, 30}, {60, 60}, cv::Scalar(200), cv::FILLED);
  GradientScoredFast fast, unlimited({.max_corners = 100000});
  std::vector<cv::Point2f> corners, all;
  fast.detect(image, corners);
  unlimited.detect(image, all);
  EXPECT_GT(corners.size(), 0u);
  EXPECT_LT(corners.size(), 150u);
  EXPECT_EQ(corners, all);
  for (const auto& c : corners) {
    // Near the rectangle's corners, never on its straight sides' middles.
    const bool near_x = c.x <= 33 || c.x >= 57, near_y = c.y <= 33 || c.y >= 57;
    EXPECT_TRUE(near_x && near_y) << c;
  }
}

TEST(GradientScoredFast, NonMaxSuppressionOnPlateausIsWhyItIsOff) {
  cv::Mat image(100, 100, CV_8UC1, cv::Scalar(0));
  cv::rectangle(image, {30, 30}, {60, 60}, cv::Scalar(200), cv::FILLED);
  GradientScoredFast suppressed({.nonmax_suppression = true});
  std::vector<cv::Point2f> corners;
  suppressed.detect(image, corners);
  EXPECT_TRUE(corners.empty());  // equal scores suppress each other: documented in the Config
}

TEST(GradientScoredFast, EmptyImageGivesNoCorners) {
  GradientScoredFast fast;
  std::vector<cv::Point2f> corners{{1, 1}};
  fast.detect(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), corners);
  EXPECT_TRUE(corners.empty());
}

TEST(GradientScoredFast, MinimumSpacingHolds) {
  const cv::Mat image = scene_image(0.15, 3);
  GradientScoredFast fast({.max_corners = 150, .min_distance_px = 12.0f});
  std::vector<cv::Point2f> corners;
  std::vector<float> scores;
  fast.detect(image, corners, &scores);
  ASSERT_GT(corners.size(), 50u);
  for (std::size_t i = 0; i < corners.size(); ++i) {
    for (std::size_t j = i + 1; j < corners.size(); ++j) {
      ASSERT_GE(cv::norm(corners[i] - corners[j]), 12.0) << i << " " << j;
    }
    if (i > 0) {
      EXPECT_GE(scores[i - 1], scores[i]);
    }
  }
}

TEST(GradientScoredFast, RejectsBadConfigAndImageType) {
  EXPECT_THROW(GradientScoredFast({.threshold = 0}), ConfigError);
  EXPECT_THROW(GradientScoredFast({.max_corners = 0}), ConfigError);
  EXPECT_THROW(GradientScoredFast({.min_distance_px = -1}), ConfigError);
  GradientScoredFast fast;
  std::vector<cv::Point2f> corners;
  EXPECT_THROW(fast.detect(cv::Mat(10, 10, CV_32F, cv::Scalar(0)), corners), ConfigError);
}

}  // namespace
}  // namespace evalt
