#include "evalt/evaluation/trace.hpp"

#include <gtest/gtest.h>

#include "evalt/core/error.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

TEST(Trace, RowsRoundTripThroughCsvExactly) {
  test::TempDir dir;
  std::vector<TraceRow> trace(3);
  trace[0] = {1000,
              20,
              5000,
              150,
              140,
              12.3456789012,
              12.5,
              3.25,
              16.75,
              12.0,
              SkipReason::none,
              0.61728394,
              0.25,
              AltitudeState::fresh,
              VelocitySource::ground_velocity};
  trace[1] = {21000,
              19,
              0,
              0,
              0,
              std::nullopt,
              12.5,
              0.5,
              18.5,
              std::nullopt,
              SkipReason::no_events,
              std::nullopt,
              0.5,
              AltitudeState::held};
  trace[2] = {40000,
              18,
              42,
              7,
              0,
              std::nullopt,
              std::nullopt,
              1,
              17,
              11.0,
              SkipReason::no_vectors,
              std::nullopt,
              std::nullopt,
              AltitudeState::none};
  trace[0].mean_flow_px = 7.25;
  trace[0].sigma_inflation = 2.5;
  write_trace_csv(dir / "t.csv", trace, true);
  EXPECT_EQ(test::read_text(dir / "t.csv"),
            "t_us,window_ms,events,features,vectors,altitude_raw_m,altitude_m,process_ms,slack_ms,gt_m,skip,"
            "altitude_raw_sigma_m,altitude_sigma_m,state,velocity_source,mean_flow_px,sigma_inflation\n"
            "1000,20,5000,150,140,12.3456789,12.5,3.25,16.75,12,,0.6173,0.25,fresh,ground-velocity,7.25,2.5\n"
            "21000,19,0,0,0,,12.5,0.5,18.5,,no events,,0.5,held,,0,1\n"
            "40000,18,42,7,0,,,1,17,11,no vectors,,,none,,0,1\n");
  const auto back = read_trace_csv(dir / "t.csv");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0].t_us, 1000);
  EXPECT_EQ(back[0].features, 150);
  EXPECT_EQ(back[0].altitude_raw_m, 12.3456789);  // nine digits
  EXPECT_EQ(back[0].gt_m, 12.0);
  EXPECT_EQ(back[1].skip, SkipReason::no_events);
  EXPECT_FALSE(back[2].altitude_m.has_value());
  EXPECT_EQ(back[2].skip, SkipReason::no_vectors);
  EXPECT_EQ(back[0].altitude_raw_sigma_m, 0.6173);  // four digits
  EXPECT_EQ(back[1].altitude_sigma_m, 0.5);
  EXPECT_EQ(back[0].state, AltitudeState::fresh);
  EXPECT_EQ(back[1].state, AltitudeState::held);
  EXPECT_EQ(back[2].state, AltitudeState::none);
  EXPECT_EQ(back[0].velocity_source, VelocitySource::ground_velocity);
  EXPECT_EQ(back[1].velocity_source, VelocitySource::none);
  EXPECT_EQ(back[0].mean_flow_px, 7.25);
  EXPECT_EQ(back[0].sigma_inflation, 2.5);
}

TEST(Trace, EveryVelocitySourceReadsBackFromItsName) {
  test::TempDir dir;
  std::vector<TraceRow> rows;
  for (const auto& source : velocity_source_names) {
    TraceRow row;
    row.velocity_source = source.value;
    rows.push_back(row);
  }
  write_trace_csv(dir / "t.csv", rows, false);
  const auto back = read_trace_csv(dir / "t.csv");
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) EXPECT_EQ(back[i].velocity_source, rows[i].velocity_source) << i;
  EXPECT_EQ(parse_velocity_source("ground-velocity-flow"), VelocitySource::ground_velocity_flow);
}

TEST(Trace, WithoutTruthThereIsNoTruthColumn) {
  test::TempDir dir;
  write_trace_csv(dir / "t.csv", std::vector<TraceRow>{TraceRow{}}, false);
  EXPECT_EQ(test::read_text(dir / "t.csv"),
            "t_us,window_ms,events,features,vectors,altitude_raw_m,altitude_m,process_ms,slack_ms,skip,"
            "altitude_raw_sigma_m,altitude_sigma_m,state,velocity_source,mean_flow_px,sigma_inflation\n"
            "0,0,0,0,0,,,0,0,,,,none,,0,1\n");
}

TEST(Trace, ASheddingRunAddsEventsUsedLastAndATraceWithoutItUsedEveryEvent) {
  test::TempDir dir;
  TraceRow row;
  row.t_us = 5000;
  row.window_ms = 10;
  row.events = 900'000;
  row.events_used = 250'000;
  write_trace_csv(dir / "shed.csv", std::vector<TraceRow>{row}, false, true);
  EXPECT_EQ(test::read_text(dir / "shed.csv"),
            "t_us,window_ms,events,features,vectors,altitude_raw_m,altitude_m,process_ms,slack_ms,skip,"
            "altitude_raw_sigma_m,altitude_sigma_m,state,velocity_source,mean_flow_px,sigma_inflation,events_used\n"
            "5000,10,900000,0,0,,,0,0,,,,none,,0,1,250000\n");
  EXPECT_EQ(read_trace_csv(dir / "shed.csv").at(0).events_used, 250'000);
  write_trace_csv(dir / "every.csv", std::vector<TraceRow>{row}, false);
  EXPECT_EQ(read_trace_csv(dir / "every.csv").at(0).events_used, 900'000);
}

TEST(Trace, TheSkipNamesAreOneTable) {
  for (const SkipReason r :
       {SkipReason::none, SkipReason::first_slice, SkipReason::no_events, SkipReason::too_few_events,
        SkipReason::no_features, SkipReason::no_vectors, SkipReason::no_imu, SkipReason::no_telemetry,
        SkipReason::unobservable, SkipReason::rejected}) {
    EXPECT_EQ(parse_skip_reason(to_string(r)), r);
  }
  EXPECT_EQ(to_string(SkipReason::no_imu), "no imu");
  EXPECT_THROW(parse_skip_reason("tired"), ConfigError);
}

TEST(Trace, BadFilesNameTheLine) {
  test::TempDir dir;
  const auto expect_error = [&](const std::string& text, const std::string& expected) {
    try {
      read_trace_csv(dir.write("bad.csv", text));
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  expect_error("t_us,window_ms\n1,2\n", "bad.csv:1: header lacks column 'events'");
  expect_error("t_us,window_ms,events,altitude_m\n1000,20,5,12.5\n2000,20,5,tall\n", "bad.csv:3: bad value 'tall'");
  expect_error("t_us,window_ms,events,altitude_m,skip\n1000,20,5,,bored\n",
               "bad.csv:2: column 'skip': unknown skip reason");
  expect_error("t_us,window_ms,events,altitude_m\n2000,20,5,1\n1000,20,5,1\n", "bad.csv:3: timestamp 1000 goes back");
  expect_error("t_us,window_ms,events,altitude_m,state\n1000,20,5,12.5,fresh\n2000,20,5,12.5,stale\n",
               "bad.csv:3: column 'state': unknown altitude state 'stale'");
  expect_error("t_us,window_ms,events,altitude_m,velocity_source\n1000,20,5,12.5,gps\n",
               "bad.csv:2: column 'velocity_source': unknown velocity source 'gps'");
  // A UTF-8 byte-order mark before the header is fine.
  EXPECT_EQ(read_trace_csv(dir.write("bom.csv", "\xEF\xBB\xBFt_us,window_ms,events,altitude_m\n1,2,3,4\n")).size(), 1u);
}

}  // namespace
}  // namespace evalt
