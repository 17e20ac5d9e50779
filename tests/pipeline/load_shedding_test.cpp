// Load shedding through the whole pipeline: the subset is the same whatever the schedule, a
// cap above every slice is the full run, and a low cap bounds every slice.
#include <gtest/gtest.h>

#include <algorithm>

#include "evalt/evaluation/metrics.hpp"
#include "evalt/evaluation/throughput.hpp"
#include "evalt/evaluation/trace.hpp"
#include "evalt/pipeline/pipeline.hpp"
#include "evalt/sim/flight_simulator.hpp"
#include "support/same_estimates.hpp"
#include "support/short_flight.hpp"

namespace evalt {
namespace {

/// Eight times denser, as a camera more sensitive or a scene more textured would be: most
/// slices then hold more events than their edge image needs.
EventBuffer densified(const EventBuffer& events, cv::Size resolution) {
  EventBuffer out;
  Densifier{.copies = 8, .resolution = resolution}.append(events, out);
  return out;
}

/// 1.5 s of the mission at 160x120, densified: about 13 000 events per 10 ms slice.
struct Dense {
  sim::FlightSimulator simulator{test::short_flight(sim::Scenario::mission, 1.5, {160, 120})};
  CameraModel camera = simulator.camera();
  EventBuffer events = densified(read_all(simulator), camera.resolution);
  FlightLogs logs = simulator.logs();
};

const Dense& dense() {
  static const Dense c;
  return c;
}

/// Fixed 10 ms windows, `threads` threads, the cap given; events pushed `chunk` at a time.
PipelineConfig shedding(std::size_t cap, int threads) {
  PipelineConfig c;
  c.adaptive_slicing = false;
  c.slicer.window_us = 10'000;
  c.shedding.max_events = cap;
  set_threads(c, threads);
  return c;
}

std::vector<TraceRow> run(const PipelineConfig& config, std::size_t chunk) {
  const Dense& f = dense();
  std::vector<TraceRow> rows;
  Pipeline p(config, f.camera, [&](const SliceResult& r) { rows.push_back(TraceRow::from(r)); });
  p.push_imu(f.logs.imu);
  p.push_telemetry(f.logs.telemetry);
  for (std::size_t i = 0; i < f.events.size(); i += chunk) {
    p.push_events(EventView(f.events).subspan(i, std::min(chunk, f.events.size() - i)));
  }
  p.finish();
  return rows;
}

TEST(LoadShedding, TheSubsetIsTheSameAtOneTwoAndThreeThreadsAndAnyBatching) {
  const auto reference = run(shedding(3000, 1), 50'000);
  ASSERT_GT(reference.size(), 80u);
  std::size_t shed = 0;
  for (const TraceRow& r : reference) shed += r.events_used < r.events ? 1 : 0;
  EXPECT_GT(shed, reference.size() / 2);
  test::expect_same_estimates(run(shedding(3000, 2), 50'000), reference);
  test::expect_same_estimates(run(shedding(3000, 3), 50'000), reference);
  test::expect_same_estimates(run(shedding(3000, 2), 777), reference);
  PipelineConfig split = shedding(3000, 2);
  split.threads.split_accumulation_from = 1000;
  test::expect_same_estimates(run(split, 20'000), reference);
}

TEST(LoadShedding, ACapAboveEverySliceIsTheRunWithEveryEvent) {
  const auto every = run(shedding(0, 1), 4096);
  for (const TraceRow& r : every) EXPECT_EQ(r.events_used, r.events);
  test::expect_same_estimates(run(shedding(10'000'000, 1), 4096), every);
}

TEST(LoadShedding, TheCapBoundsEverySliceAndTheEstimatesHold) {
  PipelineConfig every;  // adaptive windows, as shipped
  PipelineConfig capped = every;
  capped.shedding.max_events = 8000;
  const auto rows = run(capped, 50'000);
  std::int64_t used = 0, all = 0;
  for (const TraceRow& r : rows) {
    EXPECT_LE(r.events_used, 8000) << r.t_us;
    EXPECT_LE(r.events_used, r.events) << r.t_us;
    used += r.events_used;
    all += r.events;
  }
  EXPECT_LT(used, all * 3 / 4);
  const Metrics m = evaluate(rows, dense().logs.truth, 1.0);
  const Metrics full = evaluate(run(every, 50'000), dense().logs.truth, 1.0);
  EXPECT_EQ(m.events_used, used);
  EXPECT_GT(m.slices_shed, m.slices / 2);
  EXPECT_GT(m.error.coverage, 0.8);
  // About half the events of this 8x densified flight: 14 % MRE against 10 % with all of them.
  EXPECT_LT(m.error.mre, full.error.mre + 0.05);
}

TEST(LoadShedding, AutoKeepsEverySliceWithinTheEventsAndTheControllersBounds) {
  PipelineConfig c = shedding(0, 1);
  c.auto_shedding = true;
  c.shed_control.initial_cap = 20'000;
  c.shed_control.min_cap = 1000;
  const auto rows = run(c, 50'000);
  ASSERT_GT(rows.size(), 80u);
  for (const TraceRow& r : rows) {
    EXPECT_LE(r.events_used, r.events);
    EXPECT_LE(r.events_used, std::max<std::int64_t>(20'000, 2 * r.events));
  }
}

/// The binning of each slice's flow.
std::vector<int> binnings(const PipelineConfig& config, std::vector<SkipReason>* skips = nullptr) {
  const Dense& f = dense();
  std::vector<int> out;
  Pipeline p(config, f.camera, [&](const SliceResult& r) {
    out.push_back(r.binning);
    if (skips) skips->push_back(r.skip_reason);
  });
  p.push_imu(f.logs.imu);
  p.push_telemetry(f.logs.telemetry);
  p.push_events(f.events);
  p.finish();
  return out;
}

TEST(LoadShedding, AutoBinsTheFlowOnACoreTooSlowAndLeavesAConfiguredBinningAlone) {
  PipelineConfig slow = shedding(0, 1);
  slow.auto_shedding = true;
  // A core so slow that the flow's budget is 5 us a slice: any fixed part overruns it.
  slow.shed_control.target_load = 0.01;
  slow.shed_control.flow_share = 0.1;
  std::vector<SkipReason> skips;
  std::vector<int> b = binnings(slow, &skips);
  ASSERT_GT(b.size(), 80u);
  // The first slice has nothing to track, the second is cold: the third on is binned, and
  // it starts the flow afresh.
  EXPECT_EQ(b[0], 1);
  EXPECT_EQ(b[2], 1);
  EXPECT_EQ(std::count(b.begin() + 3, b.end(), 2), static_cast<std::ptrdiff_t>(b.size() - 3));
  EXPECT_EQ(skips[3], SkipReason::first_slice);
  // Not allowed to bin: it never does.
  PipelineConfig never = slow;
  never.shed_control.binning = false;
  b = binnings(never);
  EXPECT_EQ(std::count(b.begin(), b.end(), 1), static_cast<std::ptrdiff_t>(b.size()));
  // A binning the config sets stays, whatever the machine's speed.
  PipelineConfig binned = shedding(0, 1);
  binned.auto_shedding = true;
  binned.flow.binning = 2;
  b = binnings(binned);
  EXPECT_EQ(std::count(b.begin(), b.end(), 2), static_cast<std::ptrdiff_t>(b.size()));
}

}  // namespace
}  // namespace evalt
