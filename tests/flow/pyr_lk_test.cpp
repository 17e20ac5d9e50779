#include "evalt/flow/pyr_lk.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "evalt/core/error.hpp"
#include "evalt/features/gradient_scored_fast.hpp"
#include "support/synthetic_edges.hpp"

namespace evalt {
namespace {

struct Motion {
  const char* name;
  cv::Point2d shift;
  double angle_deg, scale;
  double max_median_error_px;
};

struct Accuracy {
  double median_error = 1e9;
  double tracked_fraction = 0;  // of the features whose true end lies inside the image
  std::size_t features = 0;
};

Accuracy measure(const Motion& m, double fill, unsigned seed) {
  const cv::Size size{640, 480};
  const auto scene = test::random_edge_scene(size, fill, seed);
  const auto warp = test::make_warp(m.shift, m.angle_deg, m.scale);
  const cv::Mat before = test::render(scene, size), after = test::render(scene, size, warp);
  GradientScoredFast fast;
  std::vector<cv::Point2f> corners;
  fast.detect(before, corners);
  PyrLK lk;
  Pyramid a, b;
  lk.build_pyramid(before, a);
  lk.build_pyramid(after, b);
  FlowField flow;
  lk.track(a, b, corners, flow);
  EXPECT_EQ(flow.vectors.size(), corners.size());
  std::vector<double> errors;
  std::size_t eligible = 0, good = 0;
  for (const auto& v : flow.vectors) {
    const cv::Point2d truth = test::apply(warp, v.start);
    if (truth.x < 5 || truth.y < 5 || truth.x > size.width - 6 || truth.y > size.height - 6) continue;
    ++eligible;
    if (!v.tracked) continue;
    const double e = cv::norm(cv::Point2d(v.end) - truth);
    errors.push_back(e);
    good += e < 1.0;
  }
  Accuracy acc;
  acc.features = eligible;
  if (errors.empty()) return acc;
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  acc.median_error = errors[errors.size() / 2];
  acc.tracked_fraction = static_cast<double>(good) / static_cast<double>(eligible);
  return acc;
}

TEST(PyrLK, RecoversKnownMotionOfSparseEdgeImages) {
  const Motion motions[] = {
      {"sub-pixel", {0.3, -0.45}, 0, 1, 0.3},
      {"3 px", {3, 0}, 0, 1, 0.3},
      {"3 px diagonal", {-2.1, 2.1}, 0, 1, 0.3},
      {"15 px", {0, 15}, 0, 1, 0.3},
      {"20 px", {-12, 16}, 0, 1, 0.3},
      {"40 px", {40, 0}, 0, 1, 1.0},
      {"40 px diagonal", {-28.3, -28.3}, 0, 1, 1.0},
      {"rotation 1 deg", {0, 0}, 1.0, 1, 0.3},
      {"scale 2 %", {0, 0}, 0, 1.02, 0.3},
      {"rotation 1 + scale 1 % + shift", {6, -4}, 1.0, 0.99, 0.3},
      // LK fits one translation per 50x50 window: a 2 degree turn moves the window's corners by
      // 1.7 px relative to its centre, so the error grows with the rotation, not with the shift.
      {"rotation 2 deg", {0, 0}, 2.0, 1, 0.45},
      {"scale 3 %", {0, 0}, 0, 1.03, 0.45},
  };
  for (const double fill : {0.05, 0.20}) {
    for (const auto& m : motions) {
      const Accuracy acc = measure(m, fill, 17);
      std::printf("%-26s fill %.2f: median error %.3f px, tracked %.2f of %zu\n", m.name, fill, acc.median_error,
                  acc.tracked_fraction, acc.features);
      ASSERT_GT(acc.features, 100u) << m.name;
      EXPECT_LT(acc.median_error, m.max_median_error_px) << m.name << " at fill " << fill;
      EXPECT_GE(acc.tracked_fraction, 0.8) << m.name << " at fill " << fill;
    }
  }
}

TEST(PyrLK, StreamingFormTracksBetweenConsecutiveCallsAndReusesPyramids) {
  const cv::Size size{320, 240};
  const auto scene = test::random_edge_scene(size, 0.1, 5);
  PyrLK lk({.window = {31, 31}, .levels = 3});
  GradientScoredFast fast;
  std::vector<cv::Point2f> corners;
  FlowField flow;
  cv::Mat image = test::render(scene, size, test::make_warp({0, 0}, 0, 1, {160, 120}));
  EXPECT_FALSE(lk.process(image, 10'000, corners, flow));
  EXPECT_TRUE(flow.vectors.empty());
  fast.detect(image, corners);
  // The caller overwrites its image buffer: the kept pyramid must not alias it.
  test::render(scene, size, test::make_warp({4, -2}, 0, 1, {160, 120})).copyTo(image);
  ASSERT_TRUE(lk.process(image, 30'000, corners, flow));
  EXPECT_EQ(flow.t_from, 10'000);
  EXPECT_EQ(flow.t_to, 30'000);
  EXPECT_DOUBLE_EQ(flow.interval_s(), 0.02);
  ASSERT_EQ(flow.vectors.size(), corners.size());
  std::size_t close = 0;
  for (const auto& v : flow.vectors) close += v.tracked && cv::norm(v.displacement() - cv::Point2f(4, -2)) < 0.5;
  EXPECT_GE(close, corners.size() * 8 / 10);
}

TEST(PyrLK, PointsThatLeaveTheImageAreNotTracked) {
  const cv::Size size{320, 240};
  const auto scene = test::random_edge_scene(size, 0.1, 8);
  const auto warp = test::make_warp({60, 0}, 0, 1, {160, 120});
  PyrLK lk;
  Pyramid a, b;
  lk.build_pyramid(test::render(scene, size, test::make_warp({0, 0}, 0, 1, {160, 120})), a);
  lk.build_pyramid(test::render(scene, size, warp), b);
  std::vector<cv::Point2f> points{{300, 100}, {310, 150}};
  FlowField flow;
  lk.track(a, b, points, flow);
  for (const auto& v : flow.vectors) {
    if (v.tracked) {
      EXPECT_LE(v.end.x, 319);
    }
    EXPECT_TRUE(std::isfinite(v.end.x) || !v.tracked);
  }
}

TEST(PyrLK, NothingToTrackOnBlankImages) {
  PyrLK lk;
  Pyramid a, b;
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(0));
  lk.build_pyramid(blank, a);
  lk.build_pyramid(blank, b);
  std::vector<cv::Point2f> points{{100, 100}, {200, 200}};
  FlowField flow;
  lk.track(a, b, points, flow);
  ASSERT_EQ(flow.vectors.size(), 2u);
  EXPECT_FALSE(flow.vectors[0].tracked);  // flat window: below the eigenvalue threshold
  EXPECT_FALSE(flow.vectors[1].tracked);
}

TEST(PyrLK, TracksIntoABlankImageAreRejected) {
  const cv::Size size{640, 480};
  const cv::Mat before = test::render(test::random_edge_scene(size, 0.1, 3), size);
  GradientScoredFast fast;
  std::vector<cv::Point2f> corners;
  fast.detect(before, corners);
  Pyramid a, b;
  FlowField flow;
  PyrLK checked;
  checked.build_pyramid(before, a);
  checked.build_pyramid(cv::Mat(size, CV_8UC1, cv::Scalar(0)), b);
  checked.track(a, b, corners, flow);
  EXPECT_EQ(flow.tracked_count(), 0u);
  // What the check is there for: OpenCV alone calls most of them found.
  PyrLK unchecked({.end_support_radius_px = -1});
  unchecked.track(a, b, corners, flow);
  EXPECT_GT(flow.tracked_count(), corners.size() / 2);
}

TEST(PyrLK, RejectsBadConfig) {
  EXPECT_THROW(PyrLK({.window = {3, 50}}), ConfigError);
  EXPECT_THROW(PyrLK({.levels = 0}), ConfigError);
  EXPECT_THROW(PyrLK({.max_iterations = 0}), ConfigError);
  EXPECT_THROW(PyrLK({.epsilon = 0}), ConfigError);
  PyrLK lk;
  Pyramid p;
  EXPECT_THROW(lk.build_pyramid(cv::Mat(), p), ConfigError);
}

}  // namespace
}  // namespace evalt
