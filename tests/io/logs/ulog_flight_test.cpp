// A flight recorded the real way: the events (and the camera's IMU) from the camera, the
// telemetry, the autopilot's gyro and the RTK truth from a PX4 log on the autopilot's clock.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "evalt/core/error.hpp"
#include "evalt/evaluation/flight_run.hpp"
#include "evalt/io/events/aedat4.hpp"
#include "evalt/io/flights/flight_folder.hpp"
#include "evalt/io/flights/sample_csv.hpp"
#include "evalt/io/logs/ulog_writer.hpp"
#include "evalt/sim/flight_simulator.hpp"
#include "support/gyro_logs.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

namespace fs = std::filesystem;
const fs::path tiny = fs::path(EVALT_DATA_DIR) / "flight-tiny";

/// The tiny flight's logs as a PX4 log whose clock reads the camera's plus `ahead_us`, with GPS
/// time saying the camera's clock is UTC give or take `gps_error_us`.
void write_px4_log(const fs::path& path, std::int64_t ahead_us, std::int64_t gps_error_us) {
  FlightLogs logs{read_imu_csv(tiny / "imu.csv"), read_telemetry_csv(tiny / "telemetry.csv"),
                  read_ground_truth_csv(tiny / "rtk.csv")};
  const std::int64_t first = std::min(logs.telemetry.front().t, logs.imu.front().t);
  // The autopilot's IMU at the camera IMU's own 800 Hz: the flight runs on either.
  write_px4_log(path, logs, {.boot_us = first + ahead_us, .gps_time_error_us = gps_error_us, .gyro_period_us = 1250});
}

/// The camera's recording (`dir`/events.aedat4, the tiny flight's camera) and the autopilot's
/// (`dir`/flight.ulg), without sensor CSVs.
FlightFiles camera_and_log(const fs::path& dir) {
  FlightFiles files;
  files.events = dir / "events.aedat4";
  files.camera = tiny / "camera.yaml";
  files.ulog = dir / "flight.ulg";
  return files;
}

double mre_of(RecordedFlight flight) {
  return run_flight(flight.camera, *flight.events, flight.sensors(), {}).metrics.error.mre;
}

TEST(UlogFlight, APx4LogOnItsOwnClockRunsAsTheFolderOnOne) {
  test::TempDir dir;
  write_px4_log(dir / "flight.ulg", 3'217'000, 0);
  const double folder = mre_of(read_flight_folder(tiny));
  FlightFiles files;
  files.events = tiny / "events.aedat4";
  files.camera = tiny / "camera.yaml";
  files.ulog = dir / "flight.ulg";
  FlightReadOptions options;
  options.time_offset_us = -3'217'000;
  RecordedFlight flight = read_flight(files, options);
  EXPECT_EQ(flight.truth_span.samples, static_cast<std::int64_t>(read_ground_truth_csv(tiny / "rtk.csv").size()));
  EXPECT_EQ(flight.telemetry_span.first_t, read_telemetry_csv(tiny / "telemetry.csv").front().t);
  const double ulog = mre_of(std::move(flight));
  EXPECT_GT(folder, 0.0);
  EXPECT_NEAR(ulog, folder, 0.002);

  // Without the offset the log's telemetry starts 3.2 s after the events end.
  options.time_offset_us = 0;
  RecordedFlight wrong = read_flight(files, options);
  EXPECT_NE(test::error_of([&] { (void)mre_of(std::move(wrong)); }).find("does not cover the flight"),
            std::string::npos);
}

TEST(UlogFlight, TheTimeOffsetIsFoundFromGpsTimeAndTheGyros) {
  test::TempDir dir;
  // The camera's own IMU in the AEDAT4 file, as DV records it.
  {
    Aedat4Reader events(tiny / "events.aedat4");
    Aedat4Writer out(dir / "events.aedat4", {.resolution = {160, 120}});
    EventBuffer batch;
    while (events.read_events(batch)) out.write_events(batch);
    out.write_imu(read_imu_csv(tiny / "imu.csv"));
    out.close();
  }
  write_px4_log(dir / "flight.ulg", 3'217'000, 30'000);  // GPS time 30 ms off
  const FlightFiles files = camera_and_log(dir.path());
  FlightReadOptions options;
  options.auto_time_offset = true;
  options.clock.search_us = 100'000;  // a 2 s flight: GPS time within 100 ms
  options.clock.peak_separation_us = 10'000;
  const RecordedFlight flight = read_flight(files, options);
  ASSERT_TRUE(flight.clock.has_value());
  EXPECT_NEAR(static_cast<double>(flight.time_offset_us), -3'217'000.0, 500.0);
  EXPECT_GT(flight.clock->quality, 1.2);

  // The offset is found only with a PX4 log, and with the camera's IMU.
  FlightFiles no_log = files;
  no_log.ulog.clear();
  no_log.telemetry = tiny / "telemetry.csv";
  EXPECT_THROW(read_flight(no_log, options), ConfigError);
  FlightFiles no_camera_imu = files;
  no_camera_imu.events = tiny / "events.aedat4";  // written without its IMU stream
  EXPECT_NE(test::error_of([&] { read_flight(no_camera_imu, options); }).find("give --time-offset-us"),
            std::string::npos);
}

TEST(UlogFlight, ALongFlightsClockDriftIsFoundAndEveryLogMappedThroughIt) {
  // 100 s on two clocks: the camera (a few events, its IMU in the AEDAT4 file) and the
  // autopilot, 3.217 s ahead and 50 ppm fast, 5 ms by the end. One offset would be 2.5 ms
  // off at the ends; the drift puts every sample back to well under a millisecond.
  test::TempDir dir;
  const std::int64_t start = 1'621'712'000'000'000;  // UTC, as DV stamps
  FlightLogs logs;
  logs.imu = test::gyro_log(100, 1'000, start, 0, Eigen::Matrix3d::Identity(), 21);
  for (std::int64_t t = start; t <= start + 100'000'000; t += 20'000) logs.telemetry.push_back({t, 15, 0, 0});
  for (std::int64_t t = start; t <= start + 100'000'000; t += 100'000) logs.truth.push_back({t, 30, {}});
  {
    Aedat4Writer out(dir / "events.aedat4", {.resolution = {160, 120}});
    EventBuffer batch;
    for (std::int64_t t = start + 1'000'000; t < start + 99'000'000; t += 1'000'000) {
      batch.push_back({t, 10, 10, 1});
    }
    out.write_events(batch);
    out.write_imu(logs.imu);
    out.close();
  }
  const Px4LogOptions px4{.boot_us = start + 3'217'000, .drift_ppm = 50, .gps_time_error_us = 40'000};
  write_px4_log(dir / "flight.ulg", logs, px4);
  const FlightFiles files = camera_and_log(dir.path());
  FlightReadOptions options;
  options.auto_time_offset = true;
  RecordedFlight flight = read_flight(files, options);
  ASSERT_TRUE(flight.clock.has_value());
  ASSERT_GT(flight.clock->drift_windows, 0) << flight.clock->drift_note;
  EXPECT_NEAR(flight.clock->drift_ppm, -50, 1);
  const FlightLogs mapped = flight.read_logs();
  ASSERT_EQ(mapped.telemetry.size(), logs.telemetry.size());
  double worst = 0;
  for (std::size_t i = 0; i < mapped.telemetry.size(); ++i) {
    worst = std::max(worst, std::abs(static_cast<double>(mapped.telemetry[i].t - logs.telemetry[i].t)));
  }
  EXPECT_LT(worst, 300);
}

TEST(UlogFlight, ASimulatedFlightOnTwoClocksRunsAsOnOne) {
  // Two recorders: the camera (events and its IMU) and the autopilot, whose clock is 3.217 s
  // ahead and runs 20 ppm fast; GPS time is 80 ms off.
  test::TempDir dir;
  sim::FlightSimulatorConfig c;
  c.scenario = sim::Scenario::mission;
  c.duration_s = 8;
  c.resolution = {160, 120};
  sim::FlightSimulator simulator(c);
  FlightFolderOptions folder;
  folder.imu_in_events = true;
  write_flight_folder(dir / "flight", simulator.camera(), simulator, simulator.logs(), folder);
  const FlightLogs& logs = simulator.logs();
  const std::int64_t first = std::min(logs.telemetry.front().t, logs.imu.front().t);
  const Px4LogOptions px4{.boot_us = first + 3'217'000, .drift_ppm = 20, .gps_time_error_us = 80'000};
  write_px4_log(dir / "flight" / "flight.ulg", logs, px4);

  const double one_clock = mre_of(read_flight_folder(dir / "flight"));
  FlightFiles files;
  files.events = dir / "flight" / "events.aedat4";
  files.camera = dir / "flight" / "camera.yaml";
  files.ulog = dir / "flight" / "flight.ulg";
  FlightReadOptions options;
  options.auto_time_offset = true;
  options.clock.search_us = 1'000'000;  // an 8 s flight: GPS time within 1 s
  RecordedFlight two = read_flight(files, options);
  ASSERT_TRUE(two.clock.has_value());
  // The offset at the middle of the flight, where the correlation centres it.
  const std::int64_t mid = first + 4'000'000;
  EXPECT_NEAR(static_cast<double>(two.time_offset_us), static_cast<double>(mid - px4_clock(mid, first, px4)), 500.0);
  const double two_clocks = mre_of(std::move(two));
  EXPECT_LT(one_clock, 0.1);
  EXPECT_NEAR(two_clocks, one_clock, 0.002);
}

}  // namespace
}  // namespace evalt
