#include "evalt/pipeline/pipeline.hpp"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>

#include "evalt/core/error.hpp"
#include "evalt/evaluation/metrics.hpp"
#include "evalt/evaluation/trace.hpp"
#include "evalt/sim/flight_simulator.hpp"
#include "support/same_estimates.hpp"

namespace evalt {
namespace {

sim::FlightSimulatorConfig short_mission() {
  sim::FlightSimulatorConfig c;
  c.scenario = sim::Scenario::mission;
  c.duration_s = 1.5;
  c.resolution = {160, 120};
  return c;
}

/// A short simulated flight, made once for the suite, in memory.
struct Flight {
  sim::FlightSimulator simulator{short_mission()};
  CameraModel camera = simulator.camera();
  EventBuffer events = read_all(simulator);
  std::vector<ImuSample> imu = simulator.logs().imu;
  std::vector<TelemetrySample> telemetry = simulator.logs().telemetry;
  std::vector<GroundTruthSample> truth = simulator.logs().truth;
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
  ASSERT_GT(rows.size(), 25u);
  EXPECT_EQ(rows.front().skip, SkipReason::first_slice);
  const Metrics m = evaluate(rows, flight().truth, 1.0);
  EXPECT_GT(m.error.coverage, 0.9);
  EXPECT_LT(m.error.mre, 0.15);
  for (std::size_t i = 1; i < rows.size(); ++i) EXPECT_GT(rows[i].t_us, rows[i - 1].t_us);
}

TEST(Pipeline, ResultsDoNotDependOnHowTheSourcesInterleave) {
  const auto a = run(flight(), {}, 50'000, true);
  test::expect_same_estimates(a, run(flight(), {}, 777, false));
}

TEST(Pipeline, PipelinedFlowGivesTheSameTrace) {
  PipelineConfig pipelined;
  pipelined.threads.detect_beside_track = true;
  test::expect_same_estimates(run(flight(), {}, 50'000, true), run(flight(), pipelined, 50'000, true));
}

TEST(Pipeline, AccumulatingBesideFlowGivesTheSameTraceForFixedWindows) {
  PipelineConfig sequential;
  sequential.adaptive_slicing = false;
  sequential.slicer.window_us = 15'000;
  PipelineConfig threaded = sequential;
  threaded.threads.accumulate_beside_flow = true;
  PipelineConfig all = threaded;
  all.threads.detect_beside_track = true;
  const auto reference = run(flight(), sequential, 50'000, true);
  ASSERT_GT(reference.size(), 50u);
  test::expect_same_estimates(run(flight(), threaded, 50'000, true), reference);
  test::expect_same_estimates(run(flight(), threaded, 777, false), reference);
  test::expect_same_estimates(run(flight(), all, 4096, true), reference);
  // The worker's share of large batches, merged at the slice's end, changes nothing either.
  PipelineConfig split = threaded;
  split.threads.split_accumulation_from = 1000;
  test::expect_same_estimates(run(flight(), split, 20'000, true), reference);
  test::expect_same_estimates(run(flight(), split, 3'000, false), reference);
}

TEST(Pipeline, EventTimesKeptOneInAStrideDependOnNoSplitOfTheEvents) {
  PipelineConfig sequential;
  sequential.adaptive_slicing = false;
  sequential.slicer.window_us = 15'000;
  // This flight fires about 0.06 events a pixel in a 15 ms slice: at 0.01, one event in about
  // 6 keeps its time.
  sequential.flow.event_times_per_pixel = 0.01;
  PipelineConfig split = sequential;
  split.threads.accumulate_beside_flow = true;
  split.threads.split_accumulation_from = 1000;
  const auto reference = run(flight(), sequential, 50'000, true);
  ASSERT_GT(reference.size(), 50u);
  test::expect_same_estimates(run(flight(), sequential, 777, false), reference);
  test::expect_same_estimates(run(flight(), split, 20'000, true), reference);
  test::expect_same_estimates(run(flight(), split, 3'001, false), reference);
  // And the stride is in use: every event's time gives another trace.
  PipelineConfig every = sequential;
  every.flow.event_times_per_pixel = 0;
  const auto all_times = run(flight(), every, 50'000, true);
  ASSERT_EQ(all_times.size(), reference.size());
  int differ = 0;
  for (std::size_t i = 0; i < reference.size(); ++i)
    differ += all_times[i].altitude_raw_m != reference[i].altitude_raw_m;
  EXPECT_GT(differ, 0);
}

TEST(Pipeline, AccumulatingBesideFlowAdaptsOneSliceLaterAndDeterministically) {
  PipelineConfig c;
  c.threads.accumulate_beside_flow = true;
  const auto a = run(flight(), c, 50'000, true);
  test::expect_same_estimates(run(flight(), c, 999, false), a);
  std::set<double> windows;
  for (const auto& r : a) windows.insert(r.window_ms);
  EXPECT_GT(windows.size(), 2u);  // the controller did move the window
  const Metrics m = evaluate(a, flight().truth, 1.0);
  EXPECT_LT(m.error.mre, 0.15);
}

TEST(Pipeline, AnErrorOnTheWorkerReachesTheCaller) {
  PipelineConfig c;
  c.threads.accumulate_beside_flow = true;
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
  c.sensors.max_lag_us = 0;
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
      without += r.skip == SkipReason::no_telemetry;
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
  for (const auto& r : rows) silent += r.skip == SkipReason::no_events;
  EXPECT_GE(silent, 13u);  // 300 ms of 20 ms windows
  // After the gap, estimates resume without reusing the flow from before it.
  bool resumed = false;
  for (const auto& r : rows) resumed |= r.t_us > 1'760'000 && r.altitude_raw_m.has_value();
  EXPECT_TRUE(resumed);
}

}  // namespace
}  // namespace evalt
