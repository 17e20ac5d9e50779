#include "evalt/evaluation/flight_run.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "evalt/evaluation/flow_video.hpp"
#include "evalt/evaluation/metrics.hpp"
#include "evalt/io/calibration/camera_yaml.hpp"
#include "evalt/io/flights/flight_folder.hpp"
#include "evalt/pipeline/pipeline.hpp"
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
  const FlightRun b = run_flight(folder.camera, *folder.events, folder.sensors(), {});
  test::expect_same_estimates(a.trace, b.trace);
}

TEST(FlightRun, PullingTheSensorsAlongTheEventsGivesTheRunOfAllSensorsPushedFirst) {
  sim::FlightSimulator simulator(short_landing());
  const CameraModel camera = simulator.camera();
  const EventBuffer events = read_all(simulator);
  const FlightLogs& logs = simulator.logs();
  std::vector<TraceRow> upfront;
  Pipeline pipeline({}, camera, [&](const SliceResult& r) { upfront.push_back(TraceRow::from(r)); });
  pipeline.push_imu(logs.imu);
  pipeline.push_telemetry(logs.telemetry);
  pipeline.push_events(events);
  pipeline.finish();
  for (TraceRow& r : upfront) r.gt_m = truth_at(logs.truth, r.t_us);

  EventViewSource batches(events, 4096);  // sensors pulled 4,096 events at a time
  const FlightRun run = run_flight(camera, batches, logs, {});
  ASSERT_GT(run.trace.size(), 40u);
  test::expect_same_estimates(upfront, run.trace);
}

/// The run of `config` with every sensor sample pushed before the events.
std::vector<TraceRow> run_all_sensors_first(const CameraModel& camera, const EventBuffer& events,
                                            const FlightLogs& logs, const PipelineConfig& config) {
  std::vector<TraceRow> rows;
  Pipeline pipeline(config, camera, [&](const SliceResult& r) { rows.push_back(TraceRow::from(r)); });
  pipeline.push_imu(logs.imu);
  pipeline.push_telemetry(logs.telemetry);
  pipeline.push_events(events);
  pipeline.finish();
  for (TraceRow& r : rows) r.gt_m = truth_at(logs.truth, r.t_us);
  return rows;
}

TEST(FlightRun, ForgettingOldSensorSamplesKeepsWhatALookupAcrossAGapNeeds) {
  sim::FlightSimulatorConfig c = short_landing();
  c.duration_s = 4.5;
  sim::FlightSimulator simulator(c);
  const CameraModel camera = simulator.camera();
  const EventBuffer events = read_all(simulator);
  FlightLogs logs = simulator.logs();
  // A 2.5 s IMU dropout, longer than the history kept, with forgetting made frequent.
  const std::int64_t t0 = events.front().t;
  std::erase_if(logs.imu, [&](const ImuSample& s) { return s.t > t0 + 1'000'000 && s.t < t0 + 3'500'000; });
  PipelineConfig config;
  config.sensors.forget_above_samples = 200;
  const std::vector<TraceRow> expected = run_all_sensors_first(camera, events, logs, config);
  EventViewSource batches(events, 4096);
  const FlightRun run = run_flight(camera, batches, logs, config);
  ASSERT_GT(run.trace.size(), 100u);
  test::expect_same_estimates(expected, run.trace);
}

/// Passes a stream on and remembers the latest time it handed out.
template <class Sample>
struct PulledUntil final : SampleSource<Sample> {
  SampleSource<Sample>& in;
  std::int64_t t = std::numeric_limits<std::int64_t>::min();
  explicit PulledUntil(SampleSource<Sample>& source) : in(source) {}
  const Sample* next() override {
    const Sample* s = in.next();
    if (s != nullptr) t = s->t;
    return s;
  }
};

TEST(FlightRun, TheLastLongWindowHasTheSensorsPastTheNewestEvent) {
  sim::FlightSimulatorConfig c = short_landing();
  c.duration_s = 4.0;
  sim::FlightSimulator simulator(c);
  const CameraModel camera = simulator.camera();
  EventBuffer events = read_all(simulator);
  const std::int64_t t0 = events.front().t;
  std::erase_if(events, [&](const Event& e) { return e.t >= t0 + 2'510'000; });  // the logs go on to 4 s
  PipelineConfig config;
  config.adaptive_slicing = false;
  config.slicer.window_us = 2'500'000;  // the flushed last slice ends 2.5 s past the newest event
  const FlightLogs& logs = simulator.logs();
  EventViewSource batches(events, 4096);
  SampleViewSource<ImuSample> imu_log(logs.imu);
  SampleViewSource<TelemetrySample> telemetry_log(logs.telemetry);
  PulledUntil<ImuSample> imu(imu_log);
  PulledUntil<TelemetrySample> telemetry(telemetry_log);
  const FlightRun run = run_flight(camera, batches, FlightSensors{imu, telemetry, nullptr}, config);
  ASSERT_EQ(run.trace.size(), 2u);
  const std::int64_t last_end = run.trace.back().t_us + config.slicer.window_us / 2;
  EXPECT_GT(last_end, events.back().t + 1'000'000);
  // The logs end (at 4 s) before the last slice does: all of them were pulled, where the
  // lookahead alone would have stopped a second past the newest event.
  EXPECT_EQ(imu.t, logs.imu.back().t);
  EXPECT_EQ(telemetry.t, logs.telemetry.back().t);
  EXPECT_GT(logs.imu.back().t, events.back().t + 1'200'000);
}

TEST(FlightRun, TheStreamedTraceFileAndTheMetricsAreThoseOfTheKeptTrace) {
  test::TempDir dir;
  RecordedFlight kept = read_flight_folder(std::filesystem::path(EVALT_DATA_DIR) / "flight-tiny");
  const FlightRun a = run_flight(kept.camera, *kept.events, kept.sensors(), {});
  RecordedFlight streamed = read_flight_folder(std::filesystem::path(EVALT_DATA_DIR) / "flight-tiny");
  FlightRunOptions options;
  options.trace_csv = dir / "trace.csv";
  options.keep_trace = false;
  const FlightRun b = run_flight(streamed.camera, *streamed.events, streamed.sensors(), {}, options);
  EXPECT_TRUE(b.trace.empty());
  ASSERT_GT(a.trace.size(), 10u);
  const std::vector<TraceRow> file = read_trace_csv(dir / "trace.csv");
  ASSERT_EQ(file.size(), a.trace.size());
  const auto same = [](std::optional<double> x, std::optional<double> y) {
    return x.has_value() == y.has_value() && (!x || std::abs(*x - *y) <= 1e-8 * std::abs(*y));  // nine digits
  };
  for (std::size_t i = 0; i < file.size(); ++i) {
    EXPECT_EQ(file[i].t_us, a.trace[i].t_us) << i;
    EXPECT_EQ(file[i].skip, a.trace[i].skip) << i;
    EXPECT_TRUE(same(file[i].altitude_m, a.trace[i].altitude_m)) << i;
    EXPECT_TRUE(same(file[i].gt_m, a.trace[i].gt_m)) << i;
  }

  // The accumulated metrics are `evaluate` over the whole trace, as `evalt eval` computes them.
  RecordedFlight again = read_flight_folder(std::filesystem::path(EVALT_DATA_DIR) / "flight-tiny");
  const std::vector<GroundTruthSample> truth = again.read_logs().truth;
  const Metrics m = evaluate(a.trace, truth, 1.0);
  for (const Metrics* x : {&a.metrics, &b.metrics}) {
    EXPECT_EQ(x->slices, m.slices);
    EXPECT_EQ(x->events_total, m.events_total);
    EXPECT_EQ(x->duration_s, m.duration_s);
    EXPECT_EQ(x->error.mre, m.error.mre);
    EXPECT_EQ(x->error.rmse_m, m.error.rmse_m);
    EXPECT_EQ(x->error.p90_rel_error, m.error.p90_rel_error);
    EXPECT_EQ(x->error.estimated, m.error.estimated);
    EXPECT_EQ(x->per_phase.size(), m.per_phase.size());
  }
  EXPECT_GT(m.error.estimated, 0);
  ASSERT_FALSE(b.plot_rows.empty());
  EXPECT_EQ(b.plot_rows.back().t_us, a.trace.back().t_us);
}

TEST(FlightRun, AKalibrCamchainGivesTheTraceOfItsOpenCVCameraFile) {
  test::TempDir dir;
  const std::filesystem::path tiny = std::filesystem::path(EVALT_DATA_DIR) / "flight-tiny";
  const CameraModel c = read_camera_yaml(tiny / "camera.yaml");
  std::string t = "cam0:\n  camera_model: pinhole\n  distortion_model: radtan\n";
  char line[200];
  std::snprintf(line, sizeof line, "  distortion_coeffs: [0, 0, 0, 0]\n  intrinsics: [%.17g, %.17g, %.17g, %.17g]\n",
                c.fx, c.fy, c.cx, c.cy);
  t += line;
  std::snprintf(line, sizeof line, "  resolution: [%d, %d]\n  tilt_deg: %.17g\n  T_cam_imu:\n", c.resolution.width,
                c.resolution.height, c.tilt_deg);
  t += line;
  for (int r = 0; r < 3; ++r) {
    std::snprintf(line, sizeof line, "  - [%.17g, %.17g, %.17g, 0.1]\n", c.R_cam_imu(r, 0), c.R_cam_imu(r, 1),
                  c.R_cam_imu(r, 2));
    t += line;
  }
  t += "  - [0, 0, 0, 1]\n";
  FlightFiles files = find_flight_files(tiny);
  RecordedFlight opencv = read_flight(files);
  const FlightRun a = run_flight(opencv.camera, *opencv.events, opencv.sensors(), {});
  files.camera = dir.write("camchain.yaml", t);
  RecordedFlight kalibr = read_flight(files);
  const FlightRun b = run_flight(kalibr.camera, *kalibr.events, kalibr.sensors(), {});
  ASSERT_GT(a.trace.size(), 10u);
  test::expect_same_estimates(a.trace, b.trace);
}

TEST(FlightRun, ATelemetryLogCutShortIsToldWithTheSlicesItLeftWithoutAltitude) {
  test::TempDir dir;
  const std::filesystem::path tiny = std::filesystem::path(EVALT_DATA_DIR) / "flight-tiny";
  RecordedFlight whole = read_flight_folder(tiny);
  EXPECT_TRUE(run_recorded_flight(whole, {}, {}).telemetry_warnings.empty());
  // The telemetry's first 0.8 s of the 2 s flight, as a log cut off in flight.
  const std::string text = test::read_text(tiny / "telemetry.csv");
  std::string cut;
  std::int64_t first_t = -1, last_t = 0;
  for (std::size_t at = 0, end; at < text.size(); at = end + 1) {
    end = text.find('\n', at);
    const std::string line = text.substr(at, end - at);
    if (at > 0) {
      const std::int64_t t = std::stoll(line.substr(0, line.find(',')));
      if (first_t < 0) first_t = t;
      if (t > first_t + 800'000) break;
      last_t = t;
    }
    cut += line + "\n";
  }
  FlightFiles files = find_flight_files(tiny);
  files.telemetry = dir.write("telemetry.csv", cut);
  RecordedFlight flight = read_flight(files);
  const FlightRun run = run_recorded_flight(flight, {}, {});
  ASSERT_EQ(run.telemetry_warnings.size(), 1u);
  std::int64_t trailing = 0;
  for (auto row = run.trace.rbegin(); row != run.trace.rend() && !row->altitude_m; ++row) ++trailing;
  EXPECT_GT(trailing, 20);
  const std::string expected = "the telemetry ends at " + std::to_string(last_t) + " us, ";
  EXPECT_EQ(run.telemetry_warnings[0].rfind(expected, 0), 0u) << run.telemetry_warnings[0];
  EXPECT_NE(run.telemetry_warnings[0].find("the last " + std::to_string(trailing) + " slices have no altitude"),
            std::string::npos)
      << run.telemetry_warnings[0];
  ASSERT_FALSE(flight.warnings.empty());
  EXPECT_EQ(flight.warnings.back().first, files.telemetry.string());
}

TEST(FlightRun, TheVideoHasAFramePerSlice) {
  test::TempDir dir;
  RecordedFlight flight = read_flight_folder(std::filesystem::path(EVALT_DATA_DIR) / "flight-tiny");
  int progress_calls = 0;
  std::int64_t last_events = 0;
  FlightRunOptions options;
  options.video_dir = dir / "video";
  options.progress = [&](std::int64_t events, std::int64_t) {
    ++progress_calls;
    EXPECT_GT(events, last_events);
    last_events = events;
  };
  const FlightRun run = run_flight(flight.camera, *flight.events, flight.sensors(), {}, options);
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
