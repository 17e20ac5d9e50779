// evalt info's description of a PX4 log (describe_ulog, its text and JSON): the real
// fixed-wing log's topics and parameters, and the caps that keep a hostile log's description
// small and linear in time.
#include "evalt/io/logs/ulog_flight.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "evalt/core/error.hpp"
#include "support/ulog_builder.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

// A real PX4 1.12 log of a fixed-wing flight (data/px4-fixedwing-ulog, MIT). The expected
// figures were decoded by a separate plain decoder, not by this reader.
const std::filesystem::path fixedwing =
    std::filesystem::path(EVALT_DATA_DIR) / "px4-fixedwing-ulog" / "log_52_2021-5-22-12-42-56.ulg";

using test::bytes_of;
std::string u64(std::uint64_t v) { return bytes_of(v); }

TEST(Ulog, InfoReportsTopicsInstancesParametersAndStrings) {
  const UlogInfo info = describe_ulog(fixedwing);
  EXPECT_EQ(info.version, 1);
  EXPECT_EQ(info.start_us, 598659116);
  EXPECT_EQ(info.file_bytes, 1417530);
  EXPECT_TRUE(info.truncation.empty());
  const auto json = nlohmann::json::parse(ulog_info_json("f.ulg", info));
  std::map<std::pair<std::string, int>, std::int64_t> samples;
  for (const auto& t : json.at("topics")) samples[{t.at("topic"), t.at("instance")}] = t.at("samples");
  const std::map<std::pair<std::string, int>, std::int64_t> expected = {
      {{"airspeed", 0}, 62},
      {{"airspeed_validated", 0}, 62},
      {{"vehicle_attitude", 0}, 1202},
      {{"vehicle_angular_velocity", 0}, 3002},
      {{"sensor_combined", 0}, 11986},
      {{"sensor_gyro", 0}, 62},
      {{"sensor_gyro", 1}, 62},
      {{"vehicle_gps_position", 0}, 62},
      {{"vehicle_global_position", 0}, 302},
      {{"vehicle_local_position", 0}, 602},
      {{"vehicle_air_data", 0}, 302},
      {{"vehicle_status", 0}, 119},
      {{"wind_estimate", 0}, 62},
      {{"wind_estimate", 1}, 62},
      {{"wind_estimate", 2}, 8},
  };
  for (const auto& [key, n] : expected) EXPECT_EQ(samples[key], n) << key.first << " " << key.second;
  EXPECT_EQ(samples.count({"distance_sensor", 0}), 0u);
  EXPECT_EQ(json.at("parameters").at("FW_AIRSPD_TRIM"), 15.0);
  EXPECT_EQ(json.at("parameters").at("SYS_AUTOSTART"), 2100);
  EXPECT_EQ(json.at("parameters").at("MAV_TYPE"), 1);
  EXPECT_EQ(json.at("info").at("sys_name"), "PX4");
  EXPECT_EQ(json.at("info").at("ver_hw"), "PX4_FMU_V5");
  EXPECT_TRUE(json.at("airspeed").get<bool>());
  EXPECT_FALSE(json.at("rtk").get<bool>());
  EXPECT_EQ(json.at("gps_samples"), 62);
  const auto& strings = info.logged_strings;
  EXPECT_TRUE(std::any_of(strings.begin(), strings.end(), [](const std::string& s) {
    return s.find("[commander] Takeoff detected") != std::string::npos;
  }));
  // GPS time maps the autopilot's clock to UTC; the first sample's pair gives it to a few ms.
  ASSERT_TRUE(info.utc_offset_us.has_value());
  EXPECT_NEAR(static_cast<double>(*info.utc_offset_us), 1621712517200200.0 - 598654052.0, 20e3);
  EXPECT_NE(ulog_info_text("f.ulg", info).find("FW_AIRSPD_TRIM: 15"), std::string::npos);
}

TEST(Ulog, AParameterGivenTwiceTakesItsLastValueInTextAndJson) {
  test::UlogBuilder b;
  b.format("t:uint64_t timestamp;float v;");
  b.parameter("float FW_AIRSPD_TRIM", 12.0f);
  b.parameter("int32_t SYS_AUTOSTART", std::int32_t{2100});
  b.parameter("float FW_AIRSPD_TRIM", 15.0f);  // the value the log starts with, as PX4 would use it
  b.subscribe(0, 0, "t");
  b.data(0, u64(2000) + bytes_of(1.0f));
  b.parameter("float FW_AIRSPD_TRIM", 18.0f);  // changed in flight: not the start's value
  test::TempDir dir;
  b.write(dir / "p.ulg");
  UlogReader reader(dir / "p.ulg");
  ASSERT_EQ(reader.parameters().size(), 2u);
  EXPECT_EQ(reader.parameters()[0].name, "FW_AIRSPD_TRIM");  // where the key first came
  EXPECT_EQ(reader.parameters()[0].number, 15.0);
  EXPECT_EQ(reader.find_parameter("FW_AIRSPD_TRIM")->number, 15.0);
  const UlogInfo info = describe_ulog(dir / "p.ulg");
  const std::string text = ulog_info_text("p.ulg", info);
  EXPECT_NE(text.find("FW_AIRSPD_TRIM: 15\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("FW_AIRSPD_TRIM: 12"), std::string::npos) << text;
  const auto json = nlohmann::json::parse(ulog_info_json("p.ulg", info));
  EXPECT_EQ(json.at("parameters").size(), 2u);
  EXPECT_EQ(json.at("parameters").at("FW_AIRSPD_TRIM"), 15.0);
  EXPECT_EQ(json.at("parameter_changes"), 1);
}

TEST(Ulog, ParametersBeyondTheCapAreCountedNotKept) {
  test::UlogBuilder b;
  b.format("t:uint64_t timestamp;float v;");
  for (int i = 0; i < 20'000; ++i) {
    char key[32];
    std::snprintf(key, sizeof key, "int32_t P%05d", i);
    b.parameter(key, std::int32_t{i});
  }
  b.parameter("int32_t P00007", std::int32_t{-7});  // a kept key given again still takes its value
  b.subscribe(0, 0, "t");
  b.data(0, u64(2000) + bytes_of(1.0f));
  test::TempDir dir;
  b.write(dir / "p.ulg");
  const UlogInfo info = describe_ulog(dir / "p.ulg");
  const auto json = nlohmann::json::parse(ulog_info_json("p.ulg", info));
  EXPECT_EQ(json.at("parameters").size(), 16'384u);
  EXPECT_EQ(json.at("parameters").at("P00007"), -7);
  EXPECT_EQ(json.at("parameters").count("P16384"), 0u);
  EXPECT_EQ(json.at("parameters_left_out"), 20'000 - 16'384);
  EXPECT_EQ(info.parameters_left_out, 20'000 - 16'384);
  UlogReader reader(dir / "p.ulg");
  EXPECT_EQ(reader.parameters_left_out(), 20'000 - 16'384);
  ASSERT_NE(reader.find_parameter("P16383"), nullptr);
  EXPECT_EQ(reader.find_parameter("P16384"), nullptr);
  EXPECT_NE(
      ulog_info_text("p.ulg", info).find("parameters: 16384 (3616 more left out: only the first 16384 keys are kept)"),
      std::string::npos);
}

TEST(Ulog, InfoJsonTakesLinearTimeInTheValues) {
  // 200,000 values: ordered_json's insert by key searches the keys so far, which took 31 s
  // for 180,000 parameters; a linear build takes well under a second.
  UlogInfo info;
  for (int i = 0; i < 200'000; ++i) {
    std::string name = "P";  // appended, not "P" + ...: GCC 12 takes that for an overlapping copy (-Wrestrict)
    name += std::to_string(i);
    info.parameters.push_back({name, "int32_t", std::to_string(i), static_cast<double>(i)});
  }
  const auto start = std::chrono::steady_clock::now();
  const std::string text = ulog_info_json("p.ulg", info);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
  const auto json = nlohmann::json::parse(text);
  EXPECT_EQ(json.at("parameters").size(), 200'000u);
  EXPECT_EQ(json.at("parameters").at("P199999"), 199'999);
}

TEST(Ulog, LoggedStringsBeyondTheCapAreCountedNotKept) {
  test::TempDir dir;
  {
    test::UlogBuilder b;
    b.format("t:uint64_t timestamp;float v;").subscribe(0, 0, "t");
    for (int i = 0; i < 5'000; ++i) b.logged(6, 2'000 + static_cast<std::uint64_t>(i), "message " + std::to_string(i));
    b.write(dir / "many.ulg");
  }
  UlogInfo info = describe_ulog(dir / "many.ulg");
  EXPECT_EQ(info.logged_strings.size(), 4'096u);
  EXPECT_EQ(info.logged_strings.back(), "[6095 us] message 4095");
  auto json = nlohmann::json::parse(ulog_info_json("many.ulg", info));
  EXPECT_EQ(json.at("logged_strings").size(), 4'096u);
  EXPECT_EQ(json.at("logged_strings_left_out"), 5'000 - 4'096);
  EXPECT_NE(ulog_info_text("many.ulg", info)
                .find("logged strings: 4096 (904 more left out: only the first 4096, or 1 MiB of them, are kept)"),
            std::string::npos);
  {
    // Long strings: at most 1 MiB of text kept.
    test::UlogBuilder b;
    b.format("t:uint64_t timestamp;float v;").subscribe(0, 0, "t");
    for (int i = 0; i < 40; ++i) b.logged(6, 2'000, std::string(60'000, 'x'));
    b.write(dir / "long.ulg");
  }
  info = describe_ulog(dir / "long.ulg");
  std::size_t kept_bytes = 0;
  for (const std::string& s : info.logged_strings) kept_bytes += s.size();
  EXPECT_LE(kept_bytes, std::size_t{1} << 20);
  EXPECT_EQ(info.logged_strings.size(), 17u);
  json = nlohmann::json::parse(ulog_info_json("long.ulg", info));
  EXPECT_EQ(json.at("logged_strings_left_out"), 40 - 17);
}

}  // namespace
}  // namespace evalt
