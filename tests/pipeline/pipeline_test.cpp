#include "evalt/pipeline/pipeline.hpp"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>

#include "evalt/core/error.hpp"
#include "evalt/io/aedat4.hpp"
#include "evalt/io/sample_csv.hpp"
#include "evalt/pipeline/evaluation.hpp"
#include "evalt/sim/flight_simulator.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

/// A short simulated flight, made once for the suite.
struct Flight {
  test::TempDir dir;
  CameraModel camera;
  EventBuffer events;
  std::vector<ImuSample> imu;
  std::vector<TelemetrySample> telemetry;
  std::vector<GroundTruthSample> truth;

  Flight() {
    sim::FlightSimulatorConfig c;
    c.scenario = sim::Scenario::mission;
    c.duration_s = 1.5;
    c.resolution = {160, 120};
    camera = sim::simulate_flight(c, dir.path()).camera;
    Aedat4Reader r(dir / "events.aedat4");
    EventBuffer b;
    while (r.read_events(b)) events.insert(events.end(), b.begin(), b.end());
    imu = read_imu_csv(dir / "imu.csv");
    telemetry = read_telemetry_csv(dir / "telemetry.csv");
    truth = read_ground_truth_csv(dir / "rtk.csv");
  }
};

const Flight& flight() {
  static const Flight f;
  return f;
}

std::vector<TraceRow> run(const Flight& f, PipelineConfig config, std::size_t chunk, bool sensors_first) {
  std::vector<TraceRow> rows;
  Pipeline p(config, f.camera, [&](const SliceResult& r) { rows.push_back(TraceRow::from(r)); });
  if (sensors_first) {
    p.push_imu(f.imu);
    p.push_telemetry(f.telemetry);
    for (std::size_t i = 0; i < f.events.size(); i += chunk) {
      p.push_events(EventView(f.events).subspan(i, std::min(chunk, f.events.size() - i)));
    }
  } else {
    // Interleaved as a live system sees them: events first, sensors trailing by up to 60 ms.
    std::size_t imu_i = 0, tel_i = 0;
    for (std::size_t i = 0; i < f.events.size(); i += chunk) {
      const EventView batch = EventView(f.events).subspan(i, std::min(chunk, f.events.size() - i));
      p.push_events(batch);
      const std::int64_t upto = batch.back().t - 60'000;
      std::size_t j = imu_i;
      while (j < f.imu.size() && f.imu[j].t <= upto) ++j;
      p.push_imu(std::span(f.imu).subspan(imu_i, j - imu_i));
      imu_i = j;
      j = tel_i;
      while (j < f.telemetry.size() && f.telemetry[j].t <= upto) ++j;
      p.push_telemetry(std::span(f.telemetry).subspan(tel_i, j - tel_i));
      tel_i = j;
    }
    p.push_imu(std::span(f.imu).subspan(imu_i));
    p.push_telemetry(std::span(f.telemetry).subspan(tel_i));
  }
  p.finish();
  return rows;
}

TEST(Pipeline, EstimatesTheAltitudeOfASimulatedFlight) {
  const auto rows = run(flight(), {}, 50'000, true);
  ASSERT_GT(rows.size(), 50u);
  EXPECT_EQ(rows.front().skip, "first slice");
  const Metrics m = evaluate(rows, flight().truth, 1.0);
  EXPECT_GT(m.error.coverage, 0.9);
  EXPECT_LT(m.error.mre, 0.15);
  for (std::size_t i = 1; i < rows.size(); ++i) EXPECT_GT(rows[i].t_us, rows[i - 1].t_us);
}

TEST(Pipeline, ResultsDoNotDependOnHowTheSourcesInterleave) {
  const auto a = run(flight(), {}, 50'000, true);
  const auto b = run(flight(), {}, 777, false);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].t_us, b[i].t_us);
    EXPECT_EQ(a[i].events, b[i].events);
    EXPECT_EQ(a[i].vectors, b[i].vectors);
    EXPECT_EQ(a[i].altitude_raw_m, b[i].altitude_raw_m) << i;
    EXPECT_EQ(a[i].skip, b[i].skip);
  }
}

TEST(Pipeline, PipelinedFlowGivesTheSameTrace) {
  PipelineConfig pipelined;
  pipelined.flow.pipelined = true;
  const auto a = run(flight(), {}, 50'000, true), b = run(flight(), pipelined, 50'000, true);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].altitude_raw_m, b[i].altitude_raw_m) << i;
}

void expect_same_trace(const std::vector<TraceRow>& a, const std::vector<TraceRow>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].t_us, b[i].t_us) << i;
    EXPECT_EQ(a[i].events, b[i].events) << i;
    EXPECT_EQ(a[i].vectors, b[i].vectors) << i;
    EXPECT_EQ(a[i].altitude_raw_m, b[i].altitude_raw_m) << i;
    EXPECT_EQ(a[i].altitude_m, b[i].altitude_m) << i;
    EXPECT_EQ(a[i].skip, b[i].skip) << i;
  }
}

TEST(Pipeline, AccumulatingBesideFlowGivesTheSameTraceForFixedWindows) {
  PipelineConfig sequential;
  sequential.adaptive_slicing = false;
  sequential.slicer.window_us = 15'000;
  PipelineConfig threaded = sequential;
  threaded.accumulate_beside_flow = true;
  PipelineConfig all = threaded;
  all.flow.pipelined = true;
  const auto reference = run(flight(), sequential, 50'000, true);
  ASSERT_GT(reference.size(), 50u);
  expect_same_trace(run(flight(), threaded, 50'000, true), reference);
  expect_same_trace(run(flight(), threaded, 777, false), reference);
  expect_same_trace(run(flight(), all, 4096, true), reference);
  // The worker's share of large batches, merged at the slice's end, changes nothing either.
  PipelineConfig split = threaded;
  split.split_accumulation_from = 1000;
  expect_same_trace(run(flight(), split, 20'000, true), reference);
  expect_same_trace(run(flight(), split, 3'000, false), reference);
}

TEST(Pipeline, AccumulatingBesideFlowAdaptsOneSliceLaterAndDeterministically) {
  PipelineConfig c;
  c.accumulate_beside_flow = true;
  const auto a = run(flight(), c, 50'000, true);
  expect_same_trace(run(flight(), c, 999, false), a);
  std::set<double> windows;
  for (const auto& r : a) windows.insert(r.window_ms);
  EXPECT_GT(windows.size(), 2u);  // the controller did move the window
  const Metrics m = evaluate(a, flight().truth, 1.0);
  EXPECT_LT(m.error.mre, 0.15);
}

TEST(Pipeline, AnErrorOnTheWorkerReachesTheCaller) {
  PipelineConfig c;
  c.accumulate_beside_flow = true;
  int seen = 0;
  Pipeline p(c, flight().camera, [&](const SliceResult&) {
    if (++seen == 5) throw std::runtime_error("callback failed");
  });
  p.push_imu(flight().imu);
  p.push_telemetry(flight().telemetry);
  EXPECT_THROW(
      {
        p.push_events(flight().events);
        p.finish();
      },
      std::runtime_error);
  EXPECT_EQ(seen, 5);
}

TEST(Pipeline, MissingSensorDataIsReportedNotFilledIn) {
  const Flight& f = flight();
  std::vector<TraceRow> rows;
  PipelineConfig c;
  c.max_sensor_lag_us = 0;
  Pipeline p(c, f.camera, [&](const SliceResult& r) { rows.push_back(TraceRow::from(r)); });
  // Telemetry only for the first half: later slices have no airspeed.
  const std::int64_t half = (f.events.front().t + f.events.back().t) / 2;
  std::vector<TelemetrySample> first_half;
  for (const auto& s : f.telemetry) {
    if (s.t < half) first_half.push_back(s);
  }
  p.push_imu(f.imu);
  p.push_telemetry(first_half);
  p.push_events(f.events);
  p.finish();
  std::size_t without = 0, estimated_late = 0;
  for (const auto& r : rows) {
    if (r.t_us > half + 50'000) {
      without += r.skip == "no telemetry";
      estimated_late += r.altitude_raw_m.has_value();
    }
  }
  EXPECT_GT(without, 10u);
  EXPECT_EQ(estimated_late, 0u);
}

TEST(Pipeline, EmptyWindowsAreSlicesWithoutEvents) {
  const Flight& f = flight();
  EventBuffer gappy;
  for (const Event& e : f.events) {
    if (e.t < 1'400'000 || e.t > 1'700'000) gappy.push_back(e);  // 300 ms of silence
  }
  std::vector<TraceRow> rows;
  PipelineConfig c;
  c.adaptive_slicing = false;
  Pipeline p(c, f.camera, [&](const SliceResult& r) { rows.push_back(TraceRow::from(r)); });
  p.push_imu(f.imu);
  p.push_telemetry(f.telemetry);
  p.push_events(gappy);
  p.finish();
  std::size_t silent = 0;
  for (const auto& r : rows) silent += r.skip == "no events";
  EXPECT_GE(silent, 13u);  // 300 ms of 20 ms windows
  // After the gap, estimates resume without reusing the flow from before it.
  bool resumed = false;
  for (const auto& r : rows) resumed |= r.t_us > 1'760'000 && r.altitude_raw_m.has_value();
  EXPECT_TRUE(resumed);
}

TEST(PipelineConfig, TheShippedConfigIsTheDefaults) {
  const auto path = std::filesystem::path(EVALT_DATA_DIR) / "config.yaml";
  const PipelineConfig c = read_pipeline_config(path), d;
  EXPECT_EQ(c.adaptive_slicing, d.adaptive_slicing);
  EXPECT_EQ(c.adaptive.setpoint_px, d.adaptive.setpoint_px);
  EXPECT_EQ(c.adaptive.min_window_us, d.adaptive.min_window_us);
  EXPECT_EQ(c.slicer.window_us, d.slicer.window_us);
  EXPECT_EQ(c.accumulator.contribution, d.accumulator.contribution);
  EXPECT_EQ(c.flow.features.threshold, d.flow.features.threshold);
  EXPECT_EQ(c.flow.features.nonmax_suppression, d.flow.features.nonmax_suppression);
  EXPECT_EQ(c.flow.tracker.window, d.flow.tracker.window);
  EXPECT_EQ(c.flow.tracker.levels, d.flow.tracker.levels);
  EXPECT_EQ(c.flow.tracker.min_eigen_threshold, d.flow.tracker.min_eigen_threshold);
  EXPECT_EQ(c.flow.filter.max_magnitude_px, d.flow.filter.max_magnitude_px);
  EXPECT_EQ(c.derotation, d.derotation);
  EXPECT_EQ(c.altitude.aggregation, d.altitude.aggregation);
  EXPECT_EQ(c.altitude.angle_of_attack_deg, d.altitude.angle_of_attack_deg);
  EXPECT_EQ(c.filter.mode, d.filter.mode);
  EXPECT_EQ(c.filter.gain_per_s, d.filter.gain_per_s);
  EXPECT_EQ(c.flow.pipelined, d.flow.pipelined);
  EXPECT_EQ(c.accumulate_beside_flow, d.accumulate_beside_flow);
  EXPECT_EQ(c.split_accumulation_from, d.split_accumulation_from);
}

TEST(PipelineConfig, AMissingKeyKeepsTheDefault) {
  test::TempDir dir;
  const PipelineConfig c = read_pipeline_config(dir.write("config.yaml", "%YAML:1.0\ntracker:\n  window: 31\nthreads:\n  accumulate_beside_flow: 1\n")), d;
  EXPECT_EQ(c.flow.tracker.window, cv::Size(31, 31));
  EXPECT_EQ(c.flow.tracker.levels, d.flow.tracker.levels);
  EXPECT_TRUE(c.accumulate_beside_flow);
  EXPECT_EQ(c.split_accumulation_from, d.split_accumulation_from);
  EXPECT_EQ(c.filter.mode, d.filter.mode);
  EXPECT_EQ(c.derotation, d.derotation);
  EXPECT_EQ(c.altitude.aggregation, d.altitude.aggregation);
  EXPECT_EQ(c.accumulator.encoding, d.accumulator.encoding);
  EXPECT_EQ(c.adaptive_slicing, d.adaptive_slicing);
}

TEST(PipelineConfig, BadValuesNameFileAndKey) {
  test::TempDir dir;
  const std::pair<std::string, std::string> cases[] = {
      {"tracker:\n  window: big\n", "key 'tracker.window' must be a number"},
      {"derotation: \"euler\"\n", "unknown derotation method 'euler'"},
      {"altitude:\n  aggregation: \"mode\"\n", "unknown altitude aggregation"},
      {"adaptive_slicing:\n  min_window_ms: 30\n", "PIAdaptiveSlicer"},
      {"tracker:\n  levels: 0\n", "levels must be 1..8"},
      {"gyro_bias: [1, 2]\n", "gyro_bias"},
      {"threads:\n  split_accumulation_from: -5\n", "threads.split_accumulation_from"},
      {"threads:\n  accumulate_beside_flow: yes\n", "threads.accumulate_beside_flow"},
  };
  for (const auto& [text, expected] : cases) {
    const auto p = dir.write("config.yaml", "%YAML:1.0\n" + text);
    try {
      read_pipeline_config(p);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("config.yaml"), std::string::npos);
    }
  }
}

}  // namespace
}  // namespace evalt
