#include "evalt/study/study.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "evalt/core/error.hpp"
#include "evalt/study/study_jobs.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

StudySpec spec_of(test::TempDir& dir, const std::string& text) { return read_study_spec(dir.write("spec.yaml", text)); }

std::string error_of(const std::string& text) {
  test::TempDir dir;
  return test::error_of([&] { spec_of(dir, text); });
}

TEST(StudySpec, ListsMultiplyIntoAGridTheFirstKeyVaryingSlowest) {
  test::TempDir dir;
  const StudySpec spec = spec_of(dir,
                                 "name: grid\n"
                                 "flights:\n"
                                 "  efps: [100, 1000, 15000]\n"
                                 "  resolution: 80x60\n"
                                 "  seed: [1, 2]\n");
  EXPECT_EQ(spec.name, "grid");
  ASSERT_EQ(spec.flights.size(), 6u);
  EXPECT_EQ(spec.flight_keys, (std::vector<std::string>{"efps", "resolution", "seed"}));
  EXPECT_EQ(spec.swept_keys, (std::vector<std::string>{"efps", "seed"}));
  const int efps[] = {100, 100, 1000, 1000, 15000, 15000};
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(spec.flights[i].simulator.efps, efps[i]);
    EXPECT_EQ(spec.flights[i].simulator.seed, 1 + i % 2);
    EXPECT_EQ(spec.flights[i].simulator.resolution, cv::Size(80, 60));
    EXPECT_EQ(spec.flights[i].params[1], (std::pair<std::string, std::string>{"resolution", "80x60"}));
  }
  ASSERT_EQ(spec.variants.size(), 1u);  // no variants: the defaults
  EXPECT_EQ(spec.variants[0].name, "default");
}

TEST(StudySpec, AVariantsListsMultiplyTooAndOverrideTheConfig) {
  test::TempDir dir;
  const StudySpec spec = spec_of(dir,
                                 "flights: {seed: 1}\n"
                                 "variants:\n"
                                 "  base: {}\n"
                                 "  lk:\n"
                                 "    tracker: {window: [21, 50], levels: 5}\n"
                                 "  bias: {gyro_bias: [0.01, 0, 0]}\n");
  ASSERT_EQ(spec.variants.size(), 4u);
  EXPECT_EQ(spec.variants[0].name, "base");
  EXPECT_EQ(spec.variants[1].name, "lk[tracker.window=21]");
  EXPECT_EQ(spec.variants[2].name, "lk[tracker.window=50]");
  EXPECT_EQ(spec.variants[2].config.flow.tracker.window.width, 50);
  EXPECT_EQ(spec.variants[2].config.flow.tracker.levels, 5);
  EXPECT_EQ(spec.variants[3].name, "bias");  // a list-valued key is a value, not a sweep
  EXPECT_DOUBLE_EQ(spec.variants[3].config.gyro_bias.x(), 0.01);
  EXPECT_EQ(spec.variants[0].config.flow.tracker.window.width, PipelineConfig{}.flow.tracker.window.width);
}

TEST(StudySpec, AKeyGivenWithItsDefaultValueChangesNoId) {
  test::TempDir dir;
  const StudySpec a = spec_of(dir, "flights: {seed: [1, 2], resolution: 80x60}\n");
  const StudySpec b = spec_of(dir, "flights: {seed: [1, 2], resolution: 80x60, lux: 1000, buildings: 0}\n");
  const StudySpec c = spec_of(dir, "flights: {seed: [1, 3], resolution: 80x60}\n");
  // Without keyframe_px every image is rendered, whatever step_px is.
  EXPECT_EQ(spec_of(dir, "flights: {step_px: 1}\n").flights[0].id,
            spec_of(dir, "flights: {step_px: 1, keyframe_px: 1}\n").flights[0].id);
  EXPECT_EQ(spec_of(dir, "flights: {seed: 1}\n").flights[0].id,
            spec_of(dir, "flights: {seed: 1, interpolation: hermite}\n").flights[0].id);
  EXPECT_NE(spec_of(dir, "flights: {seed: 1}\n").flights[0].id,
            spec_of(dir, "flights: {seed: 1, interpolation: warp}\n").flights[0].id);
  EXPECT_EQ(spec_of(dir, "flights: {seed: 1}\n").flights[0].id,
            spec_of(dir, "flights: {seed: 1, band_stride: 1}\n").flights[0].id);
  EXPECT_EQ(spec_of(dir, "flights: {seed: 1}\n").flights[0].id,
            spec_of(dir, "flights: {seed: 1, sensor_start: first-image}\n").flights[0].id);
  EXPECT_NE(spec_of(dir, "flights: {seed: 1}\n").flights[0].id,
            spec_of(dir, "flights: {seed: 1, sensor_start: settled}\n").flights[0].id);
  EXPECT_NE(spec_of(dir, "flights: {seed: 1}\n").flights[0].id,
            spec_of(dir, "flights: {seed: 1, band_stride: 8}\n").flights[0].id);
  EXPECT_EQ(a.flights[0].id, b.flights[0].id);
  EXPECT_EQ(a.flights[1].id, b.flights[1].id);
  EXPECT_EQ(a.flights[0].id, c.flights[0].id);
  EXPECT_NE(a.flights[1].id, c.flights[1].id);
  EXPECT_NE(a.flights[0].id, a.flights[1].id);
  // The truth floor changes every result; a texture is known by its content, wherever it lies.
  const StudySpec floor = spec_of(dir, "min_gt_m: 2\nflights: {seed: [1, 2], resolution: 80x60}\n");
  EXPECT_NE(floor.variants[0].id, a.variants[0].id);
  EXPECT_EQ(floor.flights[0].id, a.flights[0].id);
  cv::imwrite((dir / "ground.png").string(), cv::Mat(8, 8, CV_8UC1, cv::Scalar(128)));
  std::filesystem::create_directories(dir / "sub");
  const std::string textured = "flights: {seed: 1, texture: ground.png}\n";
  const StudySpec direct = spec_of(dir, textured);
  const StudySpec roundabout = read_study_spec(dir.write("sub/../spec2.yaml", textured));
  EXPECT_EQ(direct.flights[0].id, roundabout.flights[0].id);
  test::TempDir elsewhere;
  std::filesystem::copy_file(dir / "ground.png", elsewhere / "ground.png");
  EXPECT_EQ(spec_of(elsewhere, textured).flights[0].id, direct.flights[0].id);
  cv::imwrite((elsewhere / "ground.png").string(), cv::Mat(8, 8, CV_8UC1, cv::Scalar(64)));
  EXPECT_NE(spec_of(elsewhere, textured).flights[0].id, direct.flights[0].id);
}

TEST(StudySpec, EveryFlightKeyIsPartOfTheFlightsId) {
  // A value off the default for every key the spec knows (the unknown-key message lists
  // them): a key left out of the id would let two different flights share results.
  const std::map<std::string, std::string> changed = {{"scenario", "cruise"},
                                                      {"duration", "2"},
                                                      {"seed", "7"},
                                                      {"resolution", "80x60"},
                                                      {"efps", "5000"},
                                                      {"sensitivity", "high"},
                                                      {"lux", "50"},
                                                      {"texture", "ground.png"},
                                                      {"texture_scale", "0.1"},
                                                      {"buildings", "2"},
                                                      {"tilt_deg", "30"},
                                                      {"fov_deg", "60"},
                                                      {"step_px", "0.25"},
                                                      {"keyframe_px", "1"},
                                                      {"gyro_bias_deg_s", "0.5"},
                                                      {"time_offset_ms", "3"},
                                                      {"telemetry_dropout_s", "1"},
                                                      {"imu_dropout_s", "1"},
                                                      {"airspeed_error_m_s", "3"},
                                                      {"ground_velocity", "0"},
                                                      {"start", "5"},
                                                      {"distortion_k1", "-0.1"},
                                                      {"wind_n", "3"},
                                                      {"wind_e", "-2"},
                                                      {"aoa_deg", "5"},
                                                      {"sideslip_deg", "1.5"},
                                                      {"turn_coordination", "0"},
                                                      {"gust", "1.5"},
                                                      {"interpolation", "warp"},
                                                      {"sensor_start", "settled"},
                                                      {"band_stride", "8"},
                                                      {"densify", "4"}};
  const std::string message = error_of("flights: {no_such_key: 1}\n");
  const auto from = message.find("(known: ") + 8;
  std::string known = message.substr(from, message.find(')', from) - from);
  std::vector<std::string> a, b;
  for (std::size_t p = 0; p != std::string::npos;) {
    const auto q = known.find(", ", p);
    a.push_back(known.substr(p, q == std::string::npos ? q : q - p));
    p = q == std::string::npos ? q : q + 2;
  }
  for (const auto& [key, value] : changed) b.push_back(key);
  std::erase(a, "group");  // a suite's label, which changes nothing simulated
  std::sort(a.begin(), a.end());
  EXPECT_EQ(a, b);
  test::TempDir dir;
  cv::imwrite((dir / "ground.png").string(), cv::Mat(8, 8, CV_8UC1, cv::Scalar(128)));
  const std::string base = spec_of(dir, "flights: {seed: 1}\n").flights[0].id;
  for (const auto& [key, value] : changed) {
    const std::string seed = key == "seed" ? "" : "seed: 1, ";
    EXPECT_NE(spec_of(dir, "flights: {" + seed + key + ": " + value + "}\n").flights[0].id, base) << key;
  }
  // Keys added later, at their defaults, keep older specs' flights (and their cached results).
  EXPECT_EQ(
      spec_of(dir, "flights: {seed: 1, sideslip_deg: 0, turn_coordination: 1, ground_velocity: 1}\n").flights[0].id,
      base);
}

TEST(StudySpec, ABadSpecNamesTheLineTheKeyAndTheReason) {
  EXPECT_NE(error_of("flights:\n  seed: 1\n  efps: 50\n").find("spec.yaml:3:9: key 'efps' must be 100..15000"),
            std::string::npos);
  EXPECT_NE(error_of("flights:\n  seed: []\n").find("spec.yaml:2:9: key 'seed' is an empty list"), std::string::npos);
  EXPECT_NE(error_of("flights:\n  scenario: loop\n").find("spec.yaml:2:13: key 'scenario': unknown scenario 'loop'"),
            std::string::npos);
  EXPECT_NE(error_of("flights:\n  sead: 1\n").find("unknown flight key 'sead'"), std::string::npos);
  EXPECT_NE(error_of("flight:\n  seed: 1\n").find("unknown key 'flight'"), std::string::npos);
  EXPECT_NE(error_of("flights: {seed: 1.5}\n").find("key 'seed' must be a whole number"), std::string::npos);
  EXPECT_NE(error_of("flights: {resolution: 80x}\n").find("key 'resolution' must be WIDTHxHEIGHT"), std::string::npos);
  EXPECT_NE(error_of("flights: {seed: 1}\nvariants:\n  v: {tracker: {windw: 5}}\n")
                .find("spec.yaml:3:6: variant 'v': unknown key 'tracker.windw' (did you mean 'tracker.window'?)"),
            std::string::npos);
  EXPECT_NE(error_of("flights: {seed: 1}\nvariants:\n  v: {features: {max_corners: 15.5}}\n").find("variant 'v'"),
            std::string::npos);
  EXPECT_NE(error_of("flights: {seed: 1, seed: 2}\n").find("key 'seed' given twice"), std::string::npos);
  EXPECT_NE(error_of("flights: [1, 2]\n").find("a group of flights must be a block of keys"), std::string::npos);
  EXPECT_NE(error_of("flights:\n  - {seed: 1}\n").find("spec.yaml:2:5: each group of flights needs a key 'group'"),
            std::string::npos);
  EXPECT_NE(error_of("flights:\n  - {group: a, seed: 1}\n  - {group: a, seed: 2}\n").find("group 'a' given twice"),
            std::string::npos);
  EXPECT_NE(error_of("flights: {scenario: landing, start: 30}\n").find("past the scenario's end"), std::string::npos);
  EXPECT_NE(error_of("flights: {seed: 1}\nvariants: {}\n").find("key 'variants' is empty"), std::string::npos);
  EXPECT_NE(error_of("a: [\n").find("not a valid YAML study spec"), std::string::npos);
  EXPECT_NE(error_of("name: x\n").find("missing key 'flights'"), std::string::npos);
  // Five lines of aliases stand for 100,000 values.
  std::string bomb = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (const char* level : {"b", "c", "d", "e"}) {
    const char previous = static_cast<char>(level[0] - 1);
    bomb.append(level).append(": &").append(level).append(" [");
    for (int i = 0; i < 10; ++i) bomb.append(i ? ", *" : "*").append(1, previous);
    bomb.append("]\n");
  }
  bomb += "flights: {seed: 1}\nvariants:\n  v: {gyro_bias: [*e, *e]}\n";
  EXPECT_NE(error_of(bomb).find("over 100,000 values"), std::string::npos);
  // A node that contains itself: no walk over it may recurse without end.
  EXPECT_NE(error_of("flights: &c [1, *c]\n").find("spec.yaml:1:14: nested deeper than 64 levels"), std::string::npos);
  EXPECT_NE(error_of("flights: {step_px: 1, keyframe_px: 0.5}\n").find("key 'keyframe_px' must be step_px (1) .. 64"),
            std::string::npos);
  EXPECT_NE(error_of("flights: {interpolation: cubic}\n").find("key 'interpolation'"), std::string::npos);
  EXPECT_NE(error_of("flights: {sensor_start: warm}\n").find("key 'sensor_start'"), std::string::npos);
  EXPECT_NE(error_of("flights: {interpolation: warp, buildings: 2}\n").find("not with buildings"), std::string::npos);
  EXPECT_NE(error_of("flights: {band_stride: 8, keyframe_px: 2}\n").find("key 'band_stride'"), std::string::npos);
  EXPECT_NE(error_of("flights: {band_stride: 0}\n").find("key 'band_stride'"), std::string::npos);
  EXPECT_NE(error_of("flights: {seed: 1, texture: spec.yaml}\n").find("key 'texture': no image file"),
            std::string::npos);
  EXPECT_NE(error_of("flights: {seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10], efps: [100, 200, 300, 400, 500, 600, 700, 800, "
                     "900, 1000], lux: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10], tilt_deg: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10], "
                     "buildings: [0, 1], fov_deg: [10, 20, 30, 40, 50, 60, 70, 80, 90, 100]}\n")
                .find("over 100,000 flights"),
            std::string::npos);
}

TEST(StudySpec, ASecondDocumentAQuotedNumberOrANameThatBreaksATableIsRefused) {
  // yaml-cpp's Load took the first document and dropped the rest.
  EXPECT_NE(error_of("flights: {seed: 1}\n---\nflights: {seed: 2}\n").find("spec.yaml:2:1: a second YAML document"),
            std::string::npos);
  EXPECT_NE(error_of("flights: {seed: 1}\n---\n").find("spec.yaml:2:1: a second YAML document"), std::string::npos);
  {
    test::TempDir dir;
    EXPECT_NO_THROW(spec_of(dir, "---\nflights: {seed: 1}\n...\n"));
  }
  // As the pipeline's config reader: a quoted number is a text.
  EXPECT_NE(error_of("flights: {duration: '0.3'}\n")
                .find("spec.yaml:1:21: key 'duration' must be a number, not the quoted or tagged text '0.3'"),
            std::string::npos);
  EXPECT_NE(error_of("flights: {seed: \"1\"}\n").find("key 'seed' must be a number"), std::string::npos);
  EXPECT_NE(error_of("min_gt_m: !!float 2\nflights: {seed: 1}\n").find("key 'min_gt_m' must be a number"),
            std::string::npos);
  // A line break or a '|' in a name broke summary.md's tables.
  EXPECT_NE(error_of("flights:\n  - {group: \"a\\nb\", seed: 1}\n")
                .find("spec.yaml:2:13: key 'group' must not hold a control character or '|'"),
            std::string::npos);
  EXPECT_NE(error_of("flights:\n  - {group: a|b, seed: 1}\n").find("found '|'"), std::string::npos);
  EXPECT_NE(error_of("flights: {seed: 1}\nvariants:\n  \"a\\tb\": {}\n").find("a variant's name must not hold"),
            std::string::npos);
  EXPECT_NE(error_of("name: \"x\\ry\"\nflights: {seed: 1}\n").find("key 'name' must not hold"), std::string::npos);
}

TEST(StudySpec, AFaultThatLeavesALogEmptyIsRefusedAgainstTheFlightsLength) {
  // It failed the flight after its simulation, with "run again to retry them", which could not help.
  EXPECT_NE(error_of("flights: {duration: 0.3, telemetry_dropout_s: 100}\n")
                .find("spec.yaml:1:47: key 'telemetry_dropout_s' (100 s) must be shorter than the flight (0.3 s)"),
            std::string::npos);
  // The scenario's own length from the start: the landing is 25 s long.
  EXPECT_NE(error_of("flights: {scenario: landing, start: 20, imu_dropout_s: [1, 5]}\n")
                .find("key 'imu_dropout_s' (5 s) must be shorter than the flight (5 s)"),
            std::string::npos);
  EXPECT_NE(error_of("flights: {duration: 2, time_offset_ms: -2500}\n").find("key 'time_offset_ms' (-2500 ms)"),
            std::string::npos);
  test::TempDir dir;
  EXPECT_EQ(spec_of(dir, "flights: {duration: 2, telemetry_dropout_s: 1.9, imu_dropout_s: 1, time_offset_ms: 500}\n")
                .flights.size(),
            1u);
}

TEST(StudySpec, AResolutionNeedingMoreMemoryThanTheMachineHasIsRefused) {
  sim::FlightSimulatorConfig c;
  c.resolution = {32767, 32767};
  const std::uint64_t usable = sim::usable_memory_bytes();
  if (usable == 0 || usable >= sim::simulator_memory_bytes(c)) GTEST_SKIP() << "this machine has the memory";
  EXPECT_NE(error_of("flights: {seed: 1, resolution: 32767x32767}\n")
                .find("spec.yaml:1:32: key 'resolution': 32767x32767 needs about 100.0 GiB, this machine has"),
            std::string::npos);
}

TEST(StudySpec, ASuiteIsAListOfGridsEachNamedByItsGroup) {
  test::TempDir dir;
  const StudySpec spec = spec_of(dir,
                                 "flights:\n"
                                 "  - {group: calm, scenario: cruise, duration: 2, seed: [1, 2]}\n"
                                 "  - {group: banked, scenario: mission, start: 50, duration: 3, lux: 50}\n");
  EXPECT_EQ(spec.flight_keys, (std::vector<std::string>{"group", "scenario", "duration", "seed", "start", "lux"}));
  EXPECT_EQ(spec.swept_keys, (std::vector<std::string>{"group"}));
  EXPECT_TRUE(spec.suite);
  // A list inside a group splits its rows of the summary.
  EXPECT_EQ(spec_of(dir, "flights:\n  - {group: a, lux: [50, 100], seed: [1, 2]}\n").swept_keys,
            (std::vector<std::string>{"group", "lux"}));
  EXPECT_EQ(spec_of(dir, "flights:\n  - {group: [a], seed: 1}\n  - {group: [b], seed: 2}\n").flights.size(), 2u);
  ASSERT_EQ(spec.flights.size(), 3u);
  using Params = std::vector<std::pair<std::string, std::string>>;
  EXPECT_EQ(
      spec.flights[1].params,
      (Params{
          {"group", "calm"}, {"scenario", "cruise"}, {"duration", "2"}, {"seed", "2"}, {"start", ""}, {"lux", ""}}));
  EXPECT_EQ(spec.flights[2].params, (Params{{"group", "banked"},
                                            {"scenario", "mission"},
                                            {"duration", "3"},
                                            {"seed", ""},
                                            {"start", "50"},
                                            {"lux", "50"}}));
  EXPECT_EQ(spec.flights[2].simulator.start_s, 50);
  EXPECT_EQ(spec.flights[2].simulator.lux, 50);
  EXPECT_EQ(spec.flights[2].simulator.seed, 1u);
  // The label is not the flight: the same settings under another group name share an id.
  const StudySpec renamed = spec_of(dir, "flights:\n  - {group: other, scenario: cruise, duration: 2, seed: 1}\n");
  EXPECT_EQ(renamed.flights[0].id, spec.flights[0].id);
}

TEST(StudySpec, TheBundledSpecsAreValid) {
  int specs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::path(EVALT_DATA_DIR) / "studies")) {
    if (entry.path().extension() != ".yaml") continue;
    const StudySpec spec = read_study_spec(entry.path());
    EXPECT_FALSE(spec.flights.empty()) << entry.path();
    ++specs;
  }
  EXPECT_GE(specs, 4);
}

TEST(StudyFaults, AreAppliedToTheSensorLogsAndNeverToTheTruth) {
  FlightLogs logs;
  for (std::int64_t t = 0; t <= 10'000'000; t += 1'000'000) {
    logs.imu.push_back({t, 0.1, 0, 0, 0, 0, 9.81});
    logs.telemetry.push_back({t, 15, 0, 0});
    logs.truth.push_back({t, 30, {}});
  }
  apply_faults(logs, {.gyro_bias_deg_s = 0.5,
                      .time_offset_ms = 2.5,
                      .telemetry_dropout_s = 2,
                      .imu_dropout_s = 0,
                      .airspeed_error_m_s = 3});
  ASSERT_EQ(logs.imu.size(), 11u);
  EXPECT_DOUBLE_EQ(logs.imu[0].gx, 0.1 + 0.5 * std::numbers::pi / 180);
  EXPECT_DOUBLE_EQ(logs.imu[0].gz, 0.5 * std::numbers::pi / 180);
  EXPECT_EQ(logs.imu[3].t, 3'002'500);
  // 2 s centred on 5 s: the samples at 4 and 5 s go; the one at 6 s (the end) stays.
  ASSERT_EQ(logs.telemetry.size(), 9u);
  EXPECT_EQ(logs.telemetry[3].t, 3'002'500);
  EXPECT_EQ(logs.telemetry[4].t, 6'002'500);
  EXPECT_DOUBLE_EQ(logs.telemetry[0].airspeed, 18);
  ASSERT_EQ(logs.truth.size(), 11u);
  EXPECT_EQ(logs.truth[3].t, 3'000'000);
  EXPECT_DOUBLE_EQ(logs.truth[3].altitude, 30);
}

TEST(StudyFaults, WithoutGroundVelocityTheTelemetryKeepsOnlyAirspeedAndAttitude) {
  FlightLogs logs;
  TelemetrySample s{0, 15, 0.1, 0.02, 0.3, 14.5};
  s.vn = 14.0;
  s.ve = 3.0;
  s.vd = -0.5;
  logs.telemetry = {s};
  apply_faults(logs, {.ground_velocity = false});
  ASSERT_EQ(logs.telemetry.size(), 1u);
  const TelemetrySample& t = logs.telemetry[0];
  EXPECT_FALSE(t.groundspeed || t.vn || t.ve || t.vd);
  EXPECT_EQ(t.airspeed, 15);
  EXPECT_EQ(t.roll, 0.1);
  EXPECT_EQ(t.yaw, 0.3);
}

TEST(Study, ASuitesSummaryGivesTheMedianTheWorstFlightAndWhereTheFilterHurt) {
  test::TempDir dir;
  const StudySpec spec = spec_of(dir,
                                 "flights:\n"
                                 "  - {group: calm, scenario: cruise, seed: [1, 2]}\n"
                                 "  - {group: banked, scenario: mission, start: 50, duration: 3}\n"
                                 "variants: {robust: {}, low-pass: {altitude_filter: {mode: low-pass}}}\n");
  const auto out = dir / "out";
  // Results written by hand: (MRE, raw MRE, coverage, within 2 sigma) per flight and variant.
  const double results[3][2][4] = {{{0.03, 0.04, 1.0, 0.9}, {0.05, 0.04, 1.0, -1}},
                                   {{0.02, 0.05, 0.99, 0.96}, {0.04, 0.05, 0.98, -1}},
                                   {{0.07, 0.06, 0.97, 0.93}, {0.10, 0.06, 0.96, -1}}};
  for (std::size_t f = 0; f < 3; ++f) {
    for (std::size_t v = 0; v < 2; ++v) {
      const double* r = results[f][v];
      const std::string within = r[3] < 0 ? "null" : std::to_string(r[3]);
      const auto path = study_result_path(out, spec.flights[f], spec.variants[v]);
      std::filesystem::create_directories(path.parent_path());
      std::ofstream(path) << "{\"report\": {\"mre\": " << r[0] << ", \"coverage\": " << r[2]
                          << ", \"within_2sigma\": " << within << "}, \"mre_raw\": " << r[1] << "}\n";
    }
  }
  EXPECT_EQ(write_study_outputs(spec, out).rows, 6);
  std::ifstream in(out / "summary.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("| robust | calm | 2 | 2 | 2.50 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| low-pass | banked | 1 | 1 | 10.00 |"), std::string::npos) << md;
  // Median of 3, 2, 7 %; worst 7 % on the banked flight; the filter hurt once; lowest
  // coverage 97 %; within 2 sigma the mean of 0.9, 0.96, 0.93. Low-pass hurt on two of three.
  EXPECT_NE(md.find("| robust | 3 | 3 | 3.00 | 7.00 | banked | 5.00 | 6.00 | 1 | 97.00 | 93.00 |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| low-pass | 3 | 3 | 5.00 | 10.00 | banked | 5.00 | 6.00 | 2 | 96.00 | - |"), std::string::npos)
      << md;
}

TEST(Study, ASummarysColumnsFollowItsHeaderWhateverOrderAGroupListsItsKeysIn) {
  test::TempDir dir;
  const StudySpec spec = spec_of(dir,
                                 "flights:\n"
                                 "  - {group: a, start: 8, aoa_deg: [2, 4]}\n"
                                 "  - {group: b, start: [9, 10], aoa_deg: 3}\n"
                                 "variants: {robust: {}}\n");
  const auto out = dir / "out";
  for (const StudyFlight& f : spec.flights) {
    const auto path = study_result_path(out, f, spec.variants[0]);
    std::filesystem::create_directories(path.parent_path());
    std::ofstream(path)
        << "{\"report\": {\"mre\": 0.01, \"coverage\": 1, \"within_2sigma\": 0.95}, \"mre_raw\": 0.02}\n";
  }
  EXPECT_EQ(write_study_outputs(spec, out).rows, 4);
  std::ifstream in(out / "summary.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // The header names each swept key once, and every row has its values in the header's order
  // (a group's flights list them in their own).
  const std::size_t header = md.find("| variant |");
  ASSERT_NE(header, std::string::npos) << md;
  const std::string head = md.substr(header, md.find('\n', header) - header);
  std::vector<std::string> keys;
  for (const char* k : {"group", "aoa_deg", "start"}) {
    ASSERT_NE(head.find(std::string(" ") + k + " |"), std::string::npos) << head;
    keys.push_back(k);
  }
  std::sort(keys.begin(), keys.end(), [&](const std::string& x, const std::string& y) {
    return head.find(" " + x + " |") < head.find(" " + y + " |");
  });
  const auto row = [&](const std::map<std::string, std::string>& values) {
    std::string r = "| robust |";
    for (const std::string& k : keys) r += " " + (values.count(k) ? values.at(k) : std::string()) + " |";
    return r;
  };
  EXPECT_NE(md.find(row({{"group", "a"}, {"aoa_deg", "4"}, {"start", "8"}}) + " 1 | 1 | 1.00 |"), std::string::npos)
      << row({{"group", "a"}, {"aoa_deg", "4"}, {"start", "8"}}) << "\n"
      << md;
  EXPECT_NE(md.find(row({{"group", "b"}, {"aoa_deg", "3"}, {"start", "10"}}) + " 1 | 1 | 1.00 |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| 100.00 | 95.00 |"), std::string::npos) << md;  // coverage, then within 2 sigma
}

TEST(StudyJobs, EachJobsSimulationGetsItsShareOfTheCores) {
  EXPECT_EQ(study_job_threads(1, 10, 8), 8);
  EXPECT_EQ(study_job_threads(2, 10, 8), 4);
  EXPECT_EQ(study_job_threads(3, 10, 8), 2);
  EXPECT_EQ(study_job_threads(8, 3, 8), 2);  // three flights: three at once
  EXPECT_EQ(study_job_threads(16, 10, 8), 1);
  EXPECT_EQ(study_job_threads(2, 10, 0), 1);  // the cores not known
}

TEST(StudyJobs, AJobRunsOnlyTheSpecItsStudyReadAndAMissingResultIsNamed) {
  test::TempDir dir;
  const auto path = dir.write("spec.yaml", "flights: {seed: 1}\nvariants: {a: {}}\n");
  const StudySpec spec = read_study_spec(path);
  ASSERT_EQ(spec.hash.size(), 16u);
  const std::vector<std::string> job = study_job_command(spec, dir / "out", spec.flights[0], "/bin/evalt");
  const std::vector<std::string> tail(job.end() - 2, job.end());
  EXPECT_EQ(tail, (std::vector<std::string>{"--spec-hash", spec.hash}));
  EXPECT_EQ(read_study_spec(path, spec.hash).flights[0].id, spec.flights[0].id);
  // Edited validly after the study began: the same flight, another variant. Its job ran the
  // new variant while the study collected under the old one's hash.
  dir.write("spec.yaml", "flights: {seed: 1}\nvariants: {a: {slicer: {window_ms: 30}}}\n");
  const StudySpec edited = read_study_spec(path);
  const std::string error = test::error_of([&] { read_study_spec(path, spec.hash); });
  EXPECT_NE(error.find("spec.yaml: changed since its study read it (content hash " + edited.hash + ", the study's " +
                       spec.hash + ")"),
            std::string::npos)
      << error;
  std::filesystem::create_directories(dir / "out");
  const StudyCollection got = write_study_outputs(spec, dir / "out");
  EXPECT_EQ(got.missing, 1);
  EXPECT_EQ(got.missing_results, std::vector<std::string>{spec.flights[0].id + "/a"});
}

TEST(StudyJobs, AFolderHoldsOneSpecsStudyAndOneRunAtATime) {
  test::TempDir dir;
  const StudySpec a = read_study_spec(dir.write("a.yaml", "flights: {seed: 1}\n"));
  const StudySpec b = read_study_spec(dir.write("b.yaml", "flights: {seed: 1}\n"));
  const auto out = dir / "out";
  create_study_folder(out);
  claim_study_folder(out, a);
  EXPECT_NO_THROW(claim_study_folder(out, a));
  // Another spec's study into it mixed the two in results.csv and summary.md.
  const std::string error = test::error_of([&] { claim_study_folder(out, b); });
  EXPECT_NE(error.find("holds the study of " + std::filesystem::weakly_canonical(dir / "a.yaml").string() +
                       " (study-spec.txt), not of " + std::filesystem::weakly_canonical(dir / "b.yaml").string()),
            std::string::npos)
      << error;
  {
    const StudyLock held = lock_study_folder(out);
    EXPECT_NE(test::error_of([&] { lock_study_folder(out); }).find("another evalt study is running into this folder"),
              std::string::npos);
    // A flight's job run twice at once: the second would remove the first's scratch flight. It
    // waits for the first (here: the lock given up), and finds the flight done.
    std::filesystem::create_directories(out / "cells" / a.flights[0].id);
    auto flight = std::make_unique<StudyLock>(out / "cells" / a.flights[0].id / "lock", "held");
    EXPECT_NE(test::error_of([&] {
                StudyLock(out / "cells" / a.flights[0].id / "lock", "held by another");
              }).find("lock: held by another"),
              std::string::npos);
    std::thread first([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      std::ofstream(study_result_path(out, a.flights[0], a.variants[0])) << "{}\n";
      flight.reset();
    });
    const auto begin = std::chrono::steady_clock::now();
    run_study_flight(a, out, a.flights[0], [](const StudyVariant&) { ADD_FAILURE() << "ran a flight done"; });
    EXPECT_GE(std::chrono::steady_clock::now() - begin, std::chrono::milliseconds(150));
    first.join();
  }
  EXPECT_NO_THROW(lock_study_folder(out));  // released with its holder
}

TEST(Study, RunsEachFlightOnceForEveryVariantAndResumes) {
  test::TempDir dir;
  const StudySpec spec =
      spec_of(dir,
              "flights: {scenario: cruise, duration: 0.6, resolution: 80x60, seed: [1, 2]}\n"
              "variants:\n  a: {}\n"
              "  b: {slicer: {window_ms: [15]}, tracker: {levels: [3]}, adaptive_slicing: {enabled: 0}}\n");
  const auto out = dir / "out";
  int runs = 0;
  for (const StudyFlight& f : spec.flights) {
    EXPECT_FALSE(study_flight_done(spec, out, f));
    run_study_flight(spec, out, f, [&](const StudyVariant&) { ++runs; });
    EXPECT_TRUE(study_flight_done(spec, out, f));
    EXPECT_FALSE(std::filesystem::exists(out / "cells" / f.id / "flight"));  // the scratch flight is gone
  }
  EXPECT_EQ(runs, 4);
  run_study_flight(spec, out, spec.flights[0], [&](const StudyVariant&) { ++runs; });
  EXPECT_EQ(runs, 4);  // done: nothing ran
  std::filesystem::remove(study_result_path(out, spec.flights[1], spec.variants[1]));
  run_study_flight(spec, out, spec.flights[1], [&](const StudyVariant& v) {
    ++runs;
    EXPECT_EQ(v.name, "b[slicer.window_ms=15,tracker.levels=3]");
  });
  EXPECT_EQ(runs, 5);
  const StudyCollection got = write_study_outputs(spec, out);
  EXPECT_EQ(got.rows, 4);
  EXPECT_EQ(got.missing, 0);
  std::ifstream csv(out / "results.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(
      header,
      "flight,scenario,duration,resolution,seed,variant,events_total,duration_s,slices,mean_meps,peak_meps,mre,"
      "mae_m,rmse_m,p90_rel_error,coverage,min_gt_m,mre_raw,coverage_raw,fresh_fraction,held_fraction,within_2sigma,"
      "realtime_fraction,mean_process_ms");
  int rows = 0;
  while (std::getline(csv, line)) {
    const std::string want = spec.flights[static_cast<std::size_t>(rows / 2)].id + ",cruise,0.6,80x60," +
                             std::to_string(1 + rows / 2) + "," +
                             (rows % 2 == 0 ? "a," : "\"b[slicer.window_ms=15,tracker.levels=3]\",");
    EXPECT_EQ(line.substr(0, want.size()), want);
    ++rows;
  }
  EXPECT_EQ(rows, 4);
}

}  // namespace
}  // namespace evalt
