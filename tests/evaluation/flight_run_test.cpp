#include "evalt/evaluation/flight_run.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "evalt/evaluation/flow_video.hpp"
#include "evalt/evaluation/metrics.hpp"
#include "evalt/io/flight_folder.hpp"
#include "evalt/sim/flight_simulator.hpp"
#include "support/same_estimates.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

sim::FlightSimulatorConfig short_landing() {
  sim::FlightSimulatorConfig c;
  c.scenario = sim::Scenario::landing;
  c.duration_s = 1.0;
  c.resolution = {160, 120};
  c.seed = 7;
  return c;
}

TEST(FlightRun, ASimulatedFlightRunsTheSameInMemoryAndFromItsFolder) {
  sim::FlightSimulator in_memory(short_landing());
  const FlightRun a = run_flight(in_memory.camera(), in_memory, in_memory.logs(), {});
  ASSERT_GT(a.trace.size(), 40u);
  const Metrics m = evaluate(a.trace, in_memory.logs().truth, 1.0);
  EXPECT_GT(m.error.coverage, 0.9);
  EXPECT_LT(m.error.mre, 0.2);
  EXPECT_TRUE(a.trace[10].gt_m.has_value());

  test::TempDir dir;
  sim::FlightSimulator to_disk(short_landing());
  write_flight_folder(dir / "flight", to_disk.camera(), to_disk, to_disk.logs());
  RecordedFlight folder = read_flight_folder(dir / "flight");
  const FlightRun b = run_flight(folder.camera, *folder.events, folder.logs, {});
  test::expect_same_estimates(a.trace, b.trace);
}

TEST(FlightRun, TheVideoHasAFramePerSlice) {
  test::TempDir dir;
  RecordedFlight flight = read_flight_folder(std::filesystem::path(EVALT_DATA_DIR) / "flight-tiny");
  int progress_calls = 0;
  std::int64_t last_events = 0;
  const FlightRun run = run_flight(flight.camera, *flight.events, flight.logs, {},
                                   {.video_dir = dir / "video", .progress = [&](std::int64_t events, std::int64_t) {
                                      ++progress_calls;
                                      EXPECT_GT(events, last_events);
                                      last_events = events;
                                    }});
  EXPECT_GT(progress_calls, 0);
  std::size_t frames = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "video"))
    frames += entry.path().extension() == ".png";
  EXPECT_EQ(frames, run.trace.size());
  EXPECT_TRUE(std::filesystem::exists(dir / "video" / flow_frame_name(run.trace.size())));
  const cv::Mat first = cv::imread((dir / "video" / flow_frame_name(1)).string());
  EXPECT_EQ(first.size(), cv::Size(320, 240));  // 160x120 scaled up 2x
}

}  // namespace
}  // namespace evalt
