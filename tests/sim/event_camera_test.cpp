#include "evalt/sim/event_camera.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <tuple>

#include <opencv2/core.hpp>

#include "evalt/core/error.hpp"

namespace evalt::sim {
namespace {

EventCameraConfig ideal() {
  EventCameraConfig c;
  c.contrast_on = c.contrast_off = 0.25;
  c.threshold_mismatch = 0;
  c.refractory_us = 0;
  c.cutoff_hz_at_1000_lux = 0;
  c.noise_rate_hz = 0;
  c.efps = 0;
  return c;
}

cv::Mat level(float v, cv::Size s = {1, 1}) { return cv::Mat(s, CV_32F, cv::Scalar(v)); }

TEST(EventCamera, ARampGivesOneEventPerThresholdAtTheCrossingTimes) {
  EventCamera pixel({1, 1}, ideal());
  pixel.reset(level(0.0f), 0);
  EventBuffer out;
  pixel.step(level(1.0f), 1000, out);  // +1.0 in log: four ON crossings, at 1/4 .. 4/4 of the step
  ASSERT_EQ(out.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(out[static_cast<std::size_t>(k)].t, 250 * (k + 1));
    EXPECT_EQ(out[static_cast<std::size_t>(k)].polarity, 1);
  }
  out.clear();
  pixel.step(level(0.1f), 2000, out);  // down 0.9: three OFF crossings (at 0.75, 0.5, 0.25)
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].t, 1000 + std::llround(0.25 / 0.9 * 1000));
  EXPECT_EQ(out[2].t, 1000 + std::llround(0.75 / 0.9 * 1000));
  for (const auto& e : out) EXPECT_EQ(e.polarity, 0);
}

TEST(EventCamera, AStaticSceneIsSilentWithoutNoise) {
  EventCamera cam({64, 48}, ideal());
  cv::Mat img(48, 64, CV_32F);
  cv::randu(img, -2.0, 0.0);
  cam.reset(img, 0);
  EventBuffer out;
  for (int k = 1; k <= 100; ++k) cam.step(img, k * 1000, out);
  EXPECT_TRUE(out.empty());
}

TEST(EventCamera, ASettledSensorStartsEachPixelBetweenTwoOfItsEvents) {
  // Started settled, a pixel's reference lies anywhere within its thresholds of its level, so a
  // step of 2.5 thresholds gives 1, 2 or 3 events (a quarter, a half, a quarter), where a sensor
  // switched on at the first image gives 2 everywhere. Then every reference trails its level by
  // under a threshold, so 1.5 thresholds down fire half the pixels.
  EventCameraConfig c = ideal();
  c.settled_start = true;
  const cv::Size size{100, 100};
  cv::Mat img(size, CV_32F);
  cv::randu(img, -2.0, 0.0);
  EventCamera cam(size, c);
  cam.reset(img, 0);
  EventBuffer out;
  for (int k = 1; k <= 10; ++k) cam.step(img, k * 1000, out);
  EXPECT_TRUE(out.empty()) << "no pixel may fire before the scene changes";
  cam.step(img + 0.625f, 11'000, out);
  std::map<int, int> per_pixel;
  for (const Event& e : out) {
    EXPECT_EQ(e.polarity, 1);
    ++per_pixel[e.y * size.width + e.x];
  }
  ASSERT_EQ(per_pixel.size(), 10'000u);
  std::map<int, int> pixels_with;  // events -> pixels
  for (const auto& [pixel, n] : per_pixel) ++pixels_with[n];
  ASSERT_EQ(pixels_with.size(), 3u);
  EXPECT_NEAR(pixels_with[1] / 1e4, 0.25, 0.02);  // binomial: 0.004 one sigma
  EXPECT_NEAR(pixels_with[2] / 1e4, 0.5, 0.02);
  EXPECT_NEAR(pixels_with[3] / 1e4, 0.25, 0.02);
  out.clear();
  cam.step(img + 0.25f, 12'000, out);
  EXPECT_NEAR(static_cast<double>(out.size()) / 1e4, 0.5, 0.03);
  for (const Event& e : out) EXPECT_EQ(e.polarity, 0);

  // The draw is the seed's: the same seed, the same events in every pixel.
  EventCamera again(size, c);
  again.reset(img, 0);
  EventBuffer repeat;
  again.step(img + 0.625f, 1000, repeat);
  std::map<int, int> repeated;
  for (const Event& e : repeat) ++repeated[e.y * size.width + e.x];
  EXPECT_EQ(repeated, per_pixel);
}

TEST(EventCamera, NoiseAppearsAtItsRate) {
  EventCameraConfig c = ideal();
  c.noise_rate_hz = 10;  // per pixel
  EventCamera cam({64, 48}, c);
  cam.reset(level(0, {64, 48}), 0);
  EventBuffer out;
  for (int k = 1; k <= 100; ++k) cam.step(level(0, {64, 48}), k * 10'000, out);  // 1 s
  EXPECT_NEAR(static_cast<double>(out.size()), 64 * 48 * 10, 64 * 48 * 10 * 0.05);
}

TEST(EventCamera, EachStepsEventsComeInTimeRowColumnAndPolarityOrder) {
  // Many crossings and much noise, with and without a readout grid: every step's events in
  // order, and the step's crossings merged with its noise events (noise at pixels that also
  // cross).
  for (const int efps : {0, 1000, 15000}) {
    EventCameraConfig c = ideal();
    c.efps = efps;
    c.noise_rate_hz = 200;
    c.refractory_us = efps == 0 ? 0 : 50;
    EventCamera cam({61, 37}, c);
    cv::Mat img(37, 61, CV_32F);
    cv::randu(img, -2.0, 0.0);
    cam.reset(img, 0);
    std::size_t total = 0, after_start = 0;
    for (int k = 1; k <= 40; ++k) {
      cv::randu(img, -2.0, 0.0);
      EventBuffer out;
      cam.step(img, k * 2'300, out);
      total += out.size();
      const auto before = [](const Event& a, const Event& b) {
        return std::tie(a.t, a.y, a.x, a.polarity) < std::tie(b.t, b.y, b.x, b.polarity);
      };
      EXPECT_TRUE(std::is_sorted(out.begin(), out.end(), before)) << "efps " << efps << ", step " << k;
      after_start += static_cast<std::size_t>(
          std::count_if(out.begin(), out.end(), [&](const Event& e) { return e.t > (k - 1) * 2'300; }));
    }
    EXPECT_GT(total, 40u * 61 * 37 / 2) << "efps " << efps;
    EXPECT_EQ(after_start, total) << "every event after its step's start";
  }
}

TEST(EventCamera, ReadoutQuantisesToTheGridWithOneEventPerPixelAndPolarity) {
  EventCameraConfig c = ideal();
  c.efps = 500;  // 2 ms readout
  c.noise_rate_hz = 50;
  EventCamera cam({32, 24}, c);
  cv::Mat img(24, 32, CV_32F, cv::Scalar(0));
  cam.reset(img, 0);
  EventBuffer all, out;
  for (int k = 1; k <= 200; ++k) {
    img += 0.37f * static_cast<float>((k % 7) - 3);  // big swings: many crossings per step
    out.clear();
    cam.step(img, k * 700, out);
    all.insert(all.end(), out.begin(), out.end());
  }
  ASSERT_GT(all.size(), 1000u);
  std::map<std::tuple<int, int, int, std::int64_t>, int> per_slot;
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].t % 2000, 0) << all[i].t;
    if (i > 0) {
      ASSERT_LE(all[i - 1].t, all[i].t);
    }
    ++per_slot[{all[i].x, all[i].y, all[i].polarity, all[i].t}];
  }
  for (const auto& [key, n] : per_slot) ASSERT_EQ(n, 1);
}

TEST(EventCamera, RefractoryPeriodDropsCrossings) {
  EventCameraConfig c = ideal();
  c.refractory_us = 400;
  EventCamera pixel({1, 1}, c);
  pixel.reset(level(0), 0);
  EventBuffer out;
  // Crossings at 250, 500, 750, 1000: 250 fires and blinds the pixel until 650, so 500 is
  // lost; 750 fires (blind until 1150) and 1000 is lost.
  pixel.step(level(1.0f), 1000, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].t, 250);
  EXPECT_EQ(out[1].t, 750);
}

TEST(EventCamera, LowLightSmearsFastChanges) {
  EventCameraConfig c = ideal();
  c.cutoff_hz_at_1000_lux = 200;
  c.lux = 1000;
  EventCamera bright({1, 1}, c);
  c.lux = 20;
  EventCamera dim({1, 1}, c);
  bright.reset(level(0), 0);
  dim.reset(level(0), 0);
  EventBuffer b, d;
  bright.step(level(1.0f), 2000, b);
  dim.step(level(1.0f), 2000, d);
  EXPECT_GT(b.size(), d.size());
}

TEST(EventCamera, SensitivityPresets) {
  EXPECT_DOUBLE_EQ(contrast_threshold(Sensitivity::very_low), 0.45);
  EXPECT_DOUBLE_EQ(contrast_threshold(Sensitivity::medium), 0.27);
  EXPECT_DOUBLE_EQ(contrast_threshold(Sensitivity::very_high), 0.06);
  EXPECT_EQ(parse_sensitivity("high"), Sensitivity::high);
  EXPECT_THROW(parse_sensitivity("max"), ConfigError);
}

}  // namespace
}  // namespace evalt::sim
