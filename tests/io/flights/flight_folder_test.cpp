#include "evalt/io/flights/flight_folder.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include <sys/stat.h>

#include "evalt/core/error.hpp"
#include "evalt/io/events/aedat4.hpp"
#include "evalt/io/calibration/camera_yaml.hpp"
#include "evalt/io/events/csv_event_writer.hpp"
#include "evalt/io/flights/sample_csv.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

namespace fs = std::filesystem;
const fs::path tiny = fs::path(EVALT_DATA_DIR) / "flight-tiny";

using test::error_of;

/// A flight folder of `events` and `telemetry` (the tiny flight's camera and IMU).
fs::path make_folder(const test::TempDir& dir, const EventBuffer& events,
                     const std::vector<TelemetrySample>& telemetry) {
  CsvEventWriter writer(dir / "events.csv");
  writer.write(events);
  writer.close();
  fs::copy_file(tiny / "camera.yaml", dir / "camera.yaml");
  fs::copy_file(tiny / "imu.csv", dir / "imu.csv");
  write_telemetry_csv(dir / "telemetry.csv", telemetry);
  return dir.path();
}

TEST(FlightFolder, FindsTheContractsFiles) {
  const FlightFiles f = find_flight_files(tiny);
  EXPECT_EQ(f.events, tiny / "events.aedat4");
  EXPECT_EQ(f.imu, tiny / "imu.csv");
  EXPECT_EQ(f.truth, tiny / "rtk.csv");
  EXPECT_EQ(f.camera, tiny / "camera.yaml");
  EXPECT_TRUE(f.config.empty());
  test::TempDir dir;
  EXPECT_NE(error_of([&] { find_flight_files(dir / "absent"); }).find("not a flight folder"), std::string::npos);
  EXPECT_NE(error_of([&] { find_flight_files(dir.path()); }).find("has no events.aedat4, events.csv or events.txt"),
            std::string::npos);
  dir.write("events.txt", "1.0 1 1 1\n");
  dir.write("events.csv", "t,x,y,p\n");
  EXPECT_EQ(find_flight_files(dir.path()).events, dir / "events.csv");  // CSV before TXT
  EXPECT_TRUE(find_flight_files(dir.path()).imu.empty());
}

TEST(FlightFolder, FilesGivenOneByOneWinOverTheFolders) {
  FlightFiles given;
  given.telemetry = "/elsewhere/telemetry.csv";
  const FlightFiles f = resolve_flight_files(tiny, given);
  EXPECT_EQ(f.telemetry, given.telemetry);
  EXPECT_EQ(f.camera, tiny / "camera.yaml");
  given.events = "e.csv";
  given.camera = "c.yaml";
  EXPECT_EQ(resolve_flight_files({}, given).events, "e.csv");  // no folder at all
  given.camera.clear();
  EXPECT_THROW(resolve_flight_files({}, given), ConfigError);
  EXPECT_THROW(resolve_flight_files({}, {}), ConfigError);
}

TEST(FlightFolder, ReadsTheTinyFlightOnTheGivenClock) {
  RecordedFlight a = read_flight_folder(tiny), b = read_flight_folder(tiny, 250);
  EXPECT_EQ(a.camera.resolution, cv::Size(160, 120));
  const FlightLogs la = a.read_logs(), lb = b.read_logs();
  ASSERT_FALSE(la.truth.empty());
  EXPECT_EQ(lb.imu.front().t, la.imu.front().t + 250);
  EXPECT_EQ(lb.telemetry.back().t, la.telemetry.back().t + 250);
  EXPECT_EQ(lb.truth.front().t, la.truth.front().t + 250);
  // The spans found when opening are those of the streams.
  EXPECT_EQ(b.telemetry_span.samples, static_cast<std::int64_t>(lb.telemetry.size()));
  EXPECT_EQ(b.telemetry_span.first_t, lb.telemetry.front().t);
  EXPECT_EQ(b.telemetry_span.last_t, lb.telemetry.back().t);
  EXPECT_EQ(b.imu_span.last_t, lb.imu.back().t);
  EXPECT_EQ(b.truth_span.samples, static_cast<std::int64_t>(lb.truth.size()));
  EXPECT_EQ(a.read_logs().imu.size(), 0u);  // streams: read once
  const EventBuffer events = read_all(*read_flight_folder(tiny).events);
  Aedat4Reader direct(tiny / "events.aedat4");
  EventBuffer expected, batch;
  while (direct.read_events(batch)) expected.insert(expected.end(), batch.begin(), batch.end());
  EXPECT_EQ(events, expected);
}

TEST(FlightFolder, TheEventsTellWhetherTheTelemetryCoversThem) {
  const EventBuffer events = {{2'000'000, 1, 1, 1}, {2'500'000, 2, 2, 0}, {3'000'000, 3, 3, 1}};
  const auto telemetry = [](std::int64_t a, std::int64_t b) {
    return std::vector<TelemetrySample>{{a, 15, 0, 0}, {b, 15, 0, 0}};
  };
  {
    test::TempDir dir;
    RecordedFlight f = read_flight_folder(make_folder(dir, events, telemetry(2'100'000, 2'900'000)));
    EXPECT_EQ(read_all(*f.events).size(), 3u);  // partial cover is fine
  }
  {
    test::TempDir dir;
    RecordedFlight f = read_flight_folder(make_folder(dir, events, telemetry(10, 20)));
    EXPECT_NE(
        error_of([&] { read_all(*f.events); }).find("telemetry ends at 20 us, before the first event at 2000000 us"),
        std::string::npos);
  }
  {
    test::TempDir dir;
    RecordedFlight f = read_flight_folder(make_folder(dir, events, telemetry(5'000'000, 6'000'000)));
    EXPECT_NE(error_of([&] {
                read_all(*f.events);
              }).find("telemetry starts at 5000000 us, after the last event at 3000000 us"),
              std::string::npos);
  }
  {
    // The IMU alike: from another time, it covers none of the flight.
    test::TempDir dir;
    const fs::path folder = make_folder(dir, events, telemetry(2'100'000, 2'900'000));
    write_imu_csv(folder / "imu.csv", std::vector<ImuSample>{{10, 0, 0, 0, 0, 0, -9.8}, {20, 0, 0, 0, 0, 0, -9.8}});
    RecordedFlight f = read_flight_folder(folder);
    EXPECT_NE(error_of([&] { read_all(*f.events); }).find("imu.csv: the IMU ends at 20 us, before the first event"),
              std::string::npos);
  }
  {
    test::TempDir dir;
    RecordedFlight f = read_flight_folder(make_folder(dir, {}, telemetry(10, 20)));
    EXPECT_NE(error_of([&] { read_all(*f.events); }).find("events.csv: no events in the file"), std::string::npos);
  }
}

TEST(FlightFolder, WhatCanBeCheckedBeforeTheFirstEventIs) {
  test::TempDir dir;
  const EventBuffer events = {{2'000'000, 1, 1, 1}};
  make_folder(dir, events, {{1'000'000, 15, 0, 0}});
  FlightFiles files = find_flight_files(dir.path());
  files.imu.clear();  // CSV events carry no IMU stream
  EXPECT_NE(error_of([&] { read_flight(files); }).find("events.csv: no IMU samples"), std::string::npos);
  write_telemetry_csv(dir / "telemetry.csv", {});
  EXPECT_NE(error_of([&] { read_flight_folder(dir.path()); }).find("telemetry.csv: no telemetry samples"),
            std::string::npos);
  // An AEDAT4 file whose sensor is not the camera's.
  test::TempDir other;
  fs::copy_file(tiny / "events.aedat4", other / "events.aedat4");
  fs::copy_file(tiny / "telemetry.csv", other / "telemetry.csv");
  fs::copy_file(tiny / "imu.csv", other / "imu.csv");
  CameraModel camera = read_camera_yaml(tiny / "camera.yaml");
  camera.resolution = {320, 240};
  camera.cx = 160;
  camera.cy = 120;
  write_camera_yaml(other / "camera.yaml", camera);
  EXPECT_NE(
      error_of([&] { read_flight_folder(other.path()); }).find("sensor is 160x120 but the camera YAML says 320x240"),
      std::string::npos);
  EXPECT_THROW(read_flight(FlightFiles{}), ConfigError);
}

TEST(FlightFolder, AWrittenFolderReadsBackExactly) {
  RecordedFlight source_flight = read_flight_folder(tiny);
  const struct {
    CameraModel camera;
    FlightLogs logs;
  } source{source_flight.camera, source_flight.read_logs()};
  const EventBuffer events = read_all(*read_flight_folder(tiny).events);
  for (const FlightEventFormat format : {FlightEventFormat::aedat4, FlightEventFormat::csv}) {
    test::TempDir dir;
    int batches = 0;
    write_flight_folder(dir / "flight", source.camera, *read_flight_folder(tiny).events, source.logs,
                        {.format = format, .source = "test", .after_batch = [&] { ++batches; }});
    EXPECT_GT(batches, 0);
    RecordedFlight back_flight = read_flight_folder(dir / "flight");
    EXPECT_EQ(back_flight.files.events.filename(),
              format == FlightEventFormat::aedat4 ? "events.aedat4" : "events.csv");
    EXPECT_EQ(read_all(*back_flight.events), events);
    const struct {
      CameraModel camera;
      FlightLogs logs;
    } back{back_flight.camera, back_flight.read_logs()};
    ASSERT_EQ(back.logs.imu.size(), source.logs.imu.size());
    for (std::size_t i = 0; i < back.logs.imu.size(); ++i) {
      EXPECT_EQ(back.logs.imu[i].t, source.logs.imu[i].t);
      EXPECT_EQ(back.logs.imu[i].gx, source.logs.imu[i].gx);
      EXPECT_EQ(back.logs.imu[i].az, source.logs.imu[i].az);
    }
    ASSERT_EQ(back.logs.truth.size(), source.logs.truth.size());
    EXPECT_EQ(back.logs.truth.back().altitude, source.logs.truth.back().altitude);
    EXPECT_EQ(back.logs.truth.back().phase, source.logs.truth.back().phase);
    EXPECT_EQ(back.camera.fx, source.camera.fx);
    EXPECT_EQ(back.camera.R_cam_imu, source.camera.R_cam_imu);
  }
}

TEST(FlightFolder, TheCamerasImuTimeShiftComesOffTheImuTimes) {
  test::TempDir dir;
  CameraModel camera = read_camera_yaml(tiny / "camera.yaml");
  camera.imu_time_shift_us = 700;  // t_imu = t_cam + 700 us
  write_camera_yaml(dir / "camera.yaml", camera);
  FlightFiles files = find_flight_files(tiny);
  RecordedFlight plain = read_flight(files, 50);
  files.camera = dir / "camera.yaml";
  RecordedFlight shifted = read_flight(files, 50);
  const FlightLogs a = plain.read_logs(), b = shifted.read_logs();
  ASSERT_EQ(a.imu.size(), b.imu.size());
  EXPECT_EQ(b.imu.front().t, a.imu.front().t - 700);
  EXPECT_EQ(b.telemetry.front().t, a.telemetry.front().t);  // the other logs keep their clock
}

TEST(FlightFolder, ASensorFileThatIsAPipeIsReadOnce) {
  test::TempDir dir;
  const fs::path fifo = dir / "telemetry.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::ifstream in(tiny / "telemetry.csv", std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  std::thread writer([&] { std::ofstream(fifo, std::ios::binary) << text; });  // one writer, one read
  FlightFiles files = find_flight_files(tiny);
  files.telemetry = fifo;
  RecordedFlight flight = read_flight(files);
  writer.join();
  const std::vector<TelemetrySample> expected = read_telemetry_csv(tiny / "telemetry.csv");
  EXPECT_EQ(flight.telemetry_span.samples, static_cast<std::int64_t>(expected.size()));
  EXPECT_EQ(flight.telemetry_span.last_t, expected.back().t);
  EXPECT_EQ(flight.read_logs().telemetry.size(), expected.size());
}

}  // namespace
}  // namespace evalt
