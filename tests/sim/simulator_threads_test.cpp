// The simulator on several threads: the same AEDAT4 bytes as on one, for each way of making the
// images, and the event camera's rows made chunk by chunk as it reads them.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "evalt/io/events/aedat4.hpp"
#include "evalt/sim/event_camera.hpp"
#include "evalt/sim/flight_simulator.hpp"
#include "support/opencv_threads.hpp"
#include "test_util.hpp"

namespace evalt::sim {
namespace {

/// The AEDAT4 file our writer makes of `config`'s flight simulated on `threads` threads.
std::string aedat4_on_threads(const FlightSimulatorConfig& config, int threads) {
  const test::OpenCvThreads pool(threads);
  const test::TempDir dir;
  const std::filesystem::path file = dir / "events.aedat4";
  FlightSimulator simulator(config);
  Aedat4Writer writer(file);
  EventBuffer batch;
  while (simulator.read(batch)) writer.write_events(batch);
  writer.close();
  return test::read_text(file);
}

/// The mission's first `duration_s` at 320x240.
FlightSimulatorConfig qvga(double duration_s) {
  FlightSimulatorConfig c;
  c.resolution = {320, 240};
  c.duration_s = duration_s;
  return c;
}

void expect_same_bytes_on_1_2_and_3_threads(const FlightSimulatorConfig& config) {
  const std::string one = aedat4_on_threads(config, 1);
  ASSERT_GT(one.size(), 100'000u);  // some thousands of events, not an empty file
  EXPECT_TRUE(one == aedat4_on_threads(config, 2)) << "2 threads";
  EXPECT_TRUE(one == aedat4_on_threads(config, 3)) << "3 threads";
}

TEST(SimulatorThreads, EveryImageRenderedGivesTheSameAedat4BytesOnOneTwoAndThreeThreads) {
  expect_same_bytes_on_1_2_and_3_threads(qvga(0.08));
}

TEST(SimulatorThreads, BandsGiveTheSameAedat4BytesOnOneTwoAndThreeThreads) {
  FlightSimulatorConfig c = qvga(0.08);
  c.band_stride = 8;
  c.resolution = {320, 235};  // a last band of 11 rows
  expect_same_bytes_on_1_2_and_3_threads(c);
}

TEST(SimulatorThreads, HermiteKeyframesAndTheWarpGiveTheSameAedat4BytesOnOneTwoAndThreeThreads) {
  FlightSimulatorConfig hermite = qvga(0.06);
  hermite.max_step_px = 0.25;
  hermite.keyframe_px = 1;
  expect_same_bytes_on_1_2_and_3_threads(hermite);
  FlightSimulatorConfig warp = qvga(0.06);
  warp.interpolation = Interpolation::warp;
  warp.keyframe_px = 4 * warp.max_step_px;
  warp.efps = 0;
  expect_same_bytes_on_1_2_and_3_threads(warp);
}

TEST(EventCamera, RowsMadeChunkByChunkGiveTheEventsOfTheWholeImage) {
  const cv::Size size(37, 2 * EventCamera::chunk_rows + 5);  // a last chunk of 5 rows
  EventCameraConfig config;
  config.noise_rate_hz = 50;
  EventCamera whole(size, config), by_rows(size, config);
  cv::Mat start(size, CV_32F);
  cv::randu(start, -2.0, 0.0);
  whole.reset(start, 0);
  by_rows.reset(start, 0);
  const test::OpenCvThreads pool(3);
  for (int k = 1; k <= 20; ++k) {
    cv::Mat next(size, CV_32F), made(size, CV_32F, cv::Scalar(99));
    cv::randu(next, -2.0, 0.0);
    EventBuffer a, b;
    whole.step(next, k * 1000, a);
    std::vector<std::atomic<int>> filled(static_cast<std::size_t>(size.height));
    by_rows.step(made, k * 1000, b, [&](cv::Range rows) {
      next.rowRange(rows).copyTo(made.rowRange(rows));
      for (int y = rows.start; y < rows.end; ++y) ++filled[static_cast<std::size_t>(y)];
    });
    ASSERT_FALSE(a.empty());
    EXPECT_EQ(a, b) << "step " << k;
    for (const auto& f : filled) EXPECT_EQ(f.load(), 1);  // each row once
  }
}

}  // namespace
}  // namespace evalt::sim
