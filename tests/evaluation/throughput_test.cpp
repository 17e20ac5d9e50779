#include "evalt/evaluation/throughput.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include <nlohmann/json.hpp>

#include "evalt/core/error.hpp"
#include "evalt/io/flights/flight_folder.hpp"

namespace evalt {
namespace {

ReplayFlight tiny(std::int64_t span_us = 10'000'000) {
  RecordedFlight flight = read_flight_folder(std::filesystem::path(EVALT_DATA_DIR) / "flight-tiny");
  return make_replay(flight.camera, *flight.events, flight.read_logs(), span_us);
}

TEST(Throughput, MeasuresEverySliceAtTheRequestedRate) {
  const ReplayFlight f = tiny();
  const ThroughputCase c = measure_throughput(f, {}, 2.0, 20'000, 1, 10);
  EXPECT_EQ(c.slices, 10);
  EXPECT_GT(c.mean_ms, 0);
  EXPECT_GE(c.max_ms, c.mean_ms);
  EXPECT_NEAR(c.slack_ms, 20 - c.mean_ms, 1e-9);
  EXPECT_GT(c.accumulate_ms, 0);
  // Densifying 30x makes accumulation costlier. Each side's fastest of three runs: a busy
  // machine that preempts one run (ctest -j) slows it, never speeds it.
  const auto fastest_accumulation = [&](double meps) {
    double fastest = std::numeric_limits<double>::infinity();
    for (int run = 0; run < 3; ++run)
      fastest = std::min(fastest, measure_throughput(f, {}, meps, 20'000, 1, 10).accumulate_ms);
    return fastest;
  };
  EXPECT_GT(fastest_accumulation(60.0), 5 * fastest_accumulation(2.0));
}

TEST(Throughput, RejectsDegenerateInput) {
  ReplayFlight empty;
  EXPECT_THROW(measure_throughput(empty, {}, 1, 10'000, 1), ConfigError);
  const ReplayFlight f = tiny();
  EXPECT_THROW(measure_throughput(f, {}, 1, 10'000, 0), ConfigError);
  // 60 windows of 20 ms fit in the 2 s flight.
  EXPECT_NO_THROW(measure_throughput(f, {}, 1, 20'000, 1, 60));
}

TEST(Throughput, AStandInForASlowerCoreDividesEveryTimeByItsSpeed) {
  const ReplayFlight f = tiny();
  // The two alternate, five runs each, so that a busy spell of the machine (ctest -j, a build
  // beside it) falls on both; each side keeps its fastest run, and its fastest stage time.
  ThroughputCase here, slower;
  here.mean_ms = slower.mean_ms = std::numeric_limits<double>::infinity();
  double here_accumulate = here.mean_ms, slower_accumulate = here.mean_ms;
  for (int run = 0; run < 5; ++run) {
    for (const double speed : {1.0, 0.25}) {
      const ThroughputCase c = measure_throughput(f, {}, 20.0, 20'000, 1, 10, {.core_speed = speed});
      ThroughputCase& best = speed == 1.0 ? here : slower;
      double& accumulate = speed == 1.0 ? here_accumulate : slower_accumulate;
      accumulate = std::min(accumulate, c.accumulate_ms);
      if (c.mean_ms < best.mean_ms) best = c;
    }
  }
  // The same slices, four times the time (at least twice, for a machine kept busy).
  EXPECT_EQ(slower.events, here.events);
  EXPECT_EQ(slower.slices, here.slices);
  EXPECT_GT(slower.mean_ms, 2 * here.mean_ms);
  EXPECT_GT(slower_accumulate, 2 * here_accumulate);
  EXPECT_NEAR(slower.slack_ms, 20 - slower.mean_ms, 1e-9);
  EXPECT_THROW(measure_throughput(f, {}, 1, 20'000, 1, 10, {.core_speed = 0.01}), ConfigError);
  EXPECT_THROW(measure_throughput(f, {}, 1, 20'000, 1, 10, {.core_speed = 1.5}), ConfigError);
}

TEST(Throughput, TheReplayIsTheFlightsFirstSpan) {
  const ReplayFlight all = tiny(), first = tiny(500'000);
  EXPECT_GT(all.events.back().t - all.events.front().t, 1'900'000);  // the whole 2 s flight
  // Reading stops at the first batch past the span.
  EXPECT_GT(first.events.back().t - first.events.front().t, 500'000);
  EXPECT_LT(first.events.size(), all.events.size());
  EXPECT_EQ(first.imu.size(), all.imu.size());
}

TEST(Throughput, APlanMeasuresEveryCaseAndItsLimit) {
  const ReplayFlight f = tiny();
  ThroughputPlan plan;
  plan.rates_meps = {1, 2};
  plan.windows_ms = {20};
  plan.threads = {1, 2};
  plan.slices = 5;
  plan.max_rate_meps = 2;
  int seen = 0;
  const ThroughputResults r = run_throughput_plan(f, plan, [&](const ThroughputCase&) { ++seen; });
  EXPECT_EQ(r.cases.size(), 4u);
  EXPECT_EQ(seen, 4);
  ASSERT_EQ(r.limits.size(), 2u);
  EXPECT_EQ(r.limits[1].threads, 2);
  const auto j = nlohmann::json::parse(throughput_json(r));
  EXPECT_EQ(j["cases"].size(), 4u);
  EXPECT_EQ(j["max_realtime"][1]["threads"], 2);
  EXPECT_DOUBLE_EQ(j["max_realtime"][0]["window_ms"].get<double>(), 20);
  EXPECT_TRUE(j["max_realtime"][0]["max_realtime_meps"].is_number());
}

}  // namespace
}  // namespace evalt
