#include "evalt/io/logs/ulog.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "evalt/core/error.hpp"
#include "evalt/io/logs/ulog_flight.hpp"
#include "support/ulog_builder.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

// A real PX4 1.12 log of a fixed-wing flight (data/px4-fixedwing-ulog, MIT). The expected
// figures were decoded by a separate plain decoder, not by this reader.
const std::filesystem::path fixedwing =
    std::filesystem::path(EVALT_DATA_DIR) / "px4-fixedwing-ulog" / "log_52_2021-5-22-12-42-56.ulg";

/// First, last, min and max of one field over a topic's samples.
struct FieldStats {
  double first = std::numeric_limits<double>::quiet_NaN(), last = first;
  double min = std::numeric_limits<double>::infinity(), max = -min;
  std::int64_t first_t = 0, last_t = 0, samples = 0;
};

std::map<std::string, FieldStats> field_stats(const std::filesystem::path& path,
                                              const std::vector<std::pair<std::string, std::string>>& wanted) {
  UlogReader reader(path);
  std::map<std::string, FieldStats> out;
  UlogMessage m;
  while (reader.next(m)) {
    if (m.kind != UlogMessage::Kind::data || m.subscription->multi_id != 0) continue;
    for (const auto& [topic, field] : wanted) {
      if (m.subscription->topic != topic) continue;
      const UlogField* f = m.subscription->format->find(field);
      if (f == nullptr) continue;
      const double v = ulog_number(m.payload, *f);
      FieldStats& s = out[topic + "." + field];
      if (s.samples++ == 0) {
        s.first = v;
        s.first_t = m.timestamp_us;
      }
      s.last = v;
      s.last_t = m.timestamp_us;
      s.min = std::min(s.min, v);
      s.max = std::max(s.max, v);
    }
  }
  EXPECT_TRUE(reader.truncation().empty());
  return out;
}

TEST(Ulog, ReadsTheRealFixedWingLogAsDecodedIndependently) {
  const auto stats = field_stats(fixedwing, {{"airspeed_validated", "indicated_airspeed_m_s"},
                                             {"airspeed_validated", "true_airspeed_m_s"},
                                             {"vehicle_attitude", "q[0]"},
                                             {"vehicle_attitude", "q[3]"},
                                             {"vehicle_angular_velocity", "xyz[0]"},
                                             {"vehicle_gps_position", "alt"},
                                             {"vehicle_gps_position", "fix_type"},
                                             {"vehicle_gps_position", "time_utc_usec"},
                                             {"vehicle_global_position", "alt"}});
  const auto& ias = stats.at("airspeed_validated.indicated_airspeed_m_s");
  EXPECT_EQ(ias.samples, 62);
  EXPECT_EQ(ias.first_t, 598667143);
  EXPECT_EQ(ias.last_t, 658667142);
  EXPECT_NEAR(ias.first, -1.2336, 5e-5);
  EXPECT_NEAR(ias.last, 14.0068, 5e-5);
  EXPECT_NEAR(ias.min, -1.8099, 5e-5);
  EXPECT_NEAR(ias.max, 20.8917, 5e-5);
  EXPECT_NEAR(stats.at("airspeed_validated.true_airspeed_m_s").max, 21.3632, 5e-5);
  const auto& qw = stats.at("vehicle_attitude.q[0]");
  EXPECT_EQ(qw.samples, 1202);
  EXPECT_EQ(qw.first_t, 598695268);
  EXPECT_EQ(qw.last_t, 658697984);
  EXPECT_NEAR(qw.first, 0.0133758, 5e-8);
  EXPECT_NEAR(stats.at("vehicle_attitude.q[3]").first, 0.9998137, 5e-8);
  const auto& gx = stats.at("vehicle_angular_velocity.xyz[0]");
  EXPECT_EQ(gx.samples, 3002);
  EXPECT_EQ(gx.first_t, 598699233);
  EXPECT_EQ(gx.last_t, 658701940);
  EXPECT_NEAR(gx.min, -1.12777, 5e-6);
  EXPECT_NEAR(gx.max, 1.76062, 5e-6);
  const auto& alt = stats.at("vehicle_gps_position.alt");
  EXPECT_EQ(alt.samples, 62);
  EXPECT_EQ(alt.first_t, 598654052);
  EXPECT_EQ(alt.last_t, 658657041);
  EXPECT_EQ(alt.first, 60228);
  EXPECT_EQ(alt.last, 62159);
  EXPECT_EQ(alt.min, 58646);
  EXPECT_EQ(alt.max, 69596);
  EXPECT_EQ(stats.at("vehicle_gps_position.fix_type").min, 3);
  EXPECT_EQ(stats.at("vehicle_gps_position.fix_type").max, 4);
  EXPECT_EQ(stats.at("vehicle_gps_position.time_utc_usec").first, 1621712517200200.0);
  EXPECT_EQ(stats.at("vehicle_gps_position.time_utc_usec").last, 1621712577200232.0);
  const auto& gpos = stats.at("vehicle_global_position.alt");
  EXPECT_EQ(gpos.samples, 302);
  EXPECT_NEAR(gpos.first, 57.2113, 5e-5);
  EXPECT_NEAR(gpos.last, 62.1901, 5e-5);
  EXPECT_NEAR(gpos.min, 57.1241, 5e-5);
  EXPECT_NEAR(gpos.max, 70.0100, 5e-5);
}

TEST(Ulog, MapsTheLogToTelemetryImuAndTruth) {
  const UlogFlight flight = read_ulog_flight(fixedwing);
  EXPECT_EQ(flight.logs.imu.size(), 11986u);  // sensor_combined
  // Less the EKF's in-run bias, 62 samples of estimator_sensor_bias: held before the first.
  EXPECT_EQ(flight.gyro_bias_samples, 62);
  UlogMapping as_logged;
  as_logged.gyro_bias_topic = "";
  const UlogFlight raw = read_ulog_flight(fixedwing, as_logged);
  ASSERT_EQ(raw.logs.imu.size(), 11986u);
  EXPECT_EQ(raw.gyro_bias_samples, 0);
  const double first_bias = raw.logs.imu.front().gx - flight.logs.imu.front().gx;
  EXPECT_NE(first_bias, 0.0);
  EXPECT_LT(std::abs(first_bias), 0.02);  // rad/s: about a degree per second at most
  EXPECT_EQ(raw.logs.imu.front().ax, flight.logs.imu.front().ax);
  EXPECT_EQ(flight.gps_samples, 62);
  EXPECT_EQ(flight.rtk_samples, 0);  // fix type 3..4: no RTK, so no truth
  EXPECT_EQ(flight.truth_source, UlogTruthSource::none);
  EXPECT_TRUE(flight.logs.truth.empty());
  // Telemetry at the attitude's times within the airspeed's span (598667143..658667142 us).
  ASSERT_FALSE(flight.logs.telemetry.empty());
  EXPECT_GE(flight.logs.telemetry.front().t, 598667143);
  EXPECT_LE(flight.logs.telemetry.back().t, 658667142);
  EXPECT_GT(flight.logs.telemetry.size(), 1150u);
  // The first attitude (q = 0.0133758, ., ., 0.9998137) is yawed about 180 degrees.
  const TelemetrySample& first = flight.logs.telemetry.front();
  ASSERT_TRUE(first.yaw.has_value());
  EXPECT_NEAR(std::abs(*first.yaw), M_PI - 2 * 0.0134, 0.01);
  EXPECT_LT(std::abs(first.roll), 0.1);
  EXPECT_TRUE(first.groundspeed.has_value());
  // The ground velocity from vehicle_local_position's vx, vy, vz, whose horizontal part is the
  // ground speed.
  ASSERT_TRUE(first.has_ground_velocity());
  EXPECT_NEAR(std::hypot(*first.vn, *first.ve), *first.groundspeed, 1e-9);
  for (const auto& s : flight.logs.telemetry) ASSERT_LE(s.airspeed, 21.3633);

  UlogMapping gyro_only;
  gyro_only.imu_topic = "vehicle_angular_velocity";
  gyro_only.min_rtk_fix = 3;  // take every fix as "RTK" to exercise the truth path
  const UlogFlight low = read_ulog_flight(fixedwing, gyro_only);
  EXPECT_EQ(low.logs.imu.size(), 3002u);
  EXPECT_EQ(low.logs.imu.front().ax, 0.0);
  ASSERT_EQ(low.logs.truth.size(), 62u);
  ASSERT_TRUE(low.ground_alt_m.has_value());  // home_position
  EXPECT_NEAR(low.logs.truth.front().altitude, 60.228 - *low.ground_alt_m, 1e-9);
  gyro_only.ground_alt_m = 58.0;
  EXPECT_NEAR(read_ulog_flight(fixedwing, gyro_only).logs.truth.front().altitude, 2.228, 1e-9);

  UlogMapping missing;
  missing.airspeed_topic = "no_such_topic";
  EXPECT_THROW(read_ulog_flight(fixedwing, missing), InputError);
  missing = {};
  missing.airspeed_field = "no_such_field";
  EXPECT_NE(test::error_of([&] { read_ulog_flight(fixedwing, missing); }).find("has no field 'no_such_field'"),
            std::string::npos);
}

/// The offsets where each message of a log ends.
std::vector<std::int64_t> message_ends(const std::filesystem::path& path) {
  UlogReader reader(path);
  std::vector<std::int64_t> starts;
  UlogMessage m;
  while (reader.next(m)) starts.push_back(m.offset);
  starts.push_back(reader.file_size());
  return starts;
}

TEST(Ulog, ALogCutAnywhereReadsItsWholeMessagesAndSaysWhereItEnds) {
  test::TempDir dir;
  std::ifstream in(fixedwing, std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(in)), {});
  const std::vector<std::int64_t> boundaries = message_ends(fixedwing);
  const std::int64_t full_messages = static_cast<std::int64_t>(boundaries.size()) - 1;
  for (int i = 0; i < 20; ++i) {
    // 20 cuts: inside the header, the flag bits, the definitions, then spread over the data.
    const std::int64_t cut = i == 0   ? 10
                             : i == 1 ? 30
                             : i == 2 ? 2'000
                                      : static_cast<std::int64_t>(all.size()) * i / 20 + i;
    const auto path = dir / ("cut" + std::to_string(i) + ".ulg");
    std::ofstream(path, std::ios::binary).write(all.data(), cut);
    if (cut < 16 + 3 + 40) {  // inside the header or the flag bits: nothing to read
      EXPECT_NE(test::error_of([&] { UlogReader r(path); }).find(": byte "), std::string::npos) << cut;
      continue;
    }
    UlogReader reader(path);
    UlogMessage m;
    std::int64_t n = 0, last_offset = -1;
    while (reader.next(m)) {
      ++n;
      last_offset = m.offset;
    }
    // Every message that ends at or before the cut is read, and none after it.
    const std::int64_t whole = std::upper_bound(boundaries.begin(), boundaries.end(), cut) - boundaries.begin() - 1;
    EXPECT_EQ(n, std::clamp<std::int64_t>(whole, 0, full_messages)) << cut;
    if (n > 0) {
      EXPECT_LT(last_offset, cut);
    }
    const bool on_boundary = std::binary_search(boundaries.begin(), boundaries.end(), cut);
    EXPECT_EQ(reader.truncation().empty(), on_boundary) << cut << ": " << reader.truncation();
    if (!on_boundary) {
      EXPECT_NE(reader.truncation().find("the log ends"), std::string::npos);
    }
  }
}

using test::bytes_of;
std::string u64(std::uint64_t v) { return bytes_of(v); }

/// A log with a nested type, an array, multi-instance topics and trailing padding.
test::UlogBuilder nested_log() {
  test::UlogBuilder b;
  b.format("vec3:float x;float y;float z;");
  b.format("pose:uint64_t timestamp;vec3[2] corners;int16_t id;uint8_t[3] flags;char[4] tag;uint8_t[5] _padding0;");
  b.info("char[3] sys_name", "PX4");
  b.parameter("float FW_AIRSPD_TRIM", 15.0f);
  b.parameter("int32_t SYS_AUTOSTART", std::int32_t{2100});
  b.subscribe(0, 0, "pose");
  b.subscribe(1, 1, "pose");
  for (std::uint64_t k = 0; k < 3; ++k) {
    for (std::uint16_t id = 0; id < 2; ++id) {
      std::string body = u64(10'000 + 1'000 * k);
      for (int c = 0; c < 6; ++c) body += bytes_of(static_cast<float>(c) + 10.0f * id + 100.0f * static_cast<float>(k));
      body += bytes_of(static_cast<std::int16_t>(-7 - id));
      body += std::string("\x01\x02\x03", 3);
      body += "abcd";  // the 5 padding bytes at the end are not logged
      b.data(id, body);
    }
    b.sync();
  }
  b.logged(6, 12'500, "hello");
  b.dropout(40);
  return b;
}

TEST(Ulog, NestedTypesArraysInstancesAndPadding) {
  test::TempDir dir;
  nested_log().write(dir / "n.ulg");
  UlogReader reader(dir / "n.ulg");
  EXPECT_EQ(reader.start_time_us(), 1000);
  ASSERT_NE(reader.find_parameter("FW_AIRSPD_TRIM"), nullptr);
  EXPECT_EQ(reader.find_parameter("FW_AIRSPD_TRIM")->number, 15.0);
  EXPECT_EQ(reader.find_parameter("SYS_AUTOSTART")->text, "2100");
  EXPECT_EQ(reader.find_info("sys_name")->text, "PX4");
  UlogMessage m;
  std::vector<double> corner_y;
  std::map<int, int> per_instance;
  int syncs = 0, strings = 0, dropouts = 0;
  while (reader.next(m)) {
    switch (m.kind) {
      case UlogMessage::Kind::data: {
        const UlogFormat& f = *m.subscription->format;
        EXPECT_EQ(f.size, 8u + 24u + 2u + 3u + 4u + 5u);
        EXPECT_EQ(f.logged_size, f.size - 5);
        ASSERT_NE(f.find("corners[1].y"), nullptr);
        EXPECT_EQ(f.find("corners[1].y")->offset, 8u + 12u + 4u);
        EXPECT_EQ(f.find("_padding0"), nullptr);
        const int instance = m.subscription->multi_id;
        ++per_instance[instance];
        corner_y.push_back(ulog_number(m.payload, *f.find("corners[1].y")));
        EXPECT_EQ(ulog_number(m.payload, *f.find("id")), -7 - instance);
        EXPECT_EQ(ulog_number(m.payload, *f.find("flags[2]")), 3);
        EXPECT_EQ(ulog_number(m.payload, *f.find("tag"), 3), 'd');
        break;
      }
      case UlogMessage::Kind::sync:
        ++syncs;
        break;
      case UlogMessage::Kind::logged_string:
        ++strings;
        EXPECT_EQ(m.text, "hello");
        EXPECT_EQ(m.timestamp_us, 12'500);
        EXPECT_EQ(m.log_level, 6);
        break;
      case UlogMessage::Kind::dropout:
        ++dropouts;
        EXPECT_EQ(m.dropout_ms, 40);
        break;
      default:
        break;
    }
  }
  EXPECT_EQ(per_instance[0], 3);
  EXPECT_EQ(per_instance[1], 3);
  EXPECT_EQ(corner_y, (std::vector<double>{4, 14, 104, 114, 204, 214}));
  EXPECT_EQ(syncs, 3);
  EXPECT_EQ(strings, 1);
  EXPECT_EQ(dropouts, 1);
  EXPECT_TRUE(reader.truncation().empty());
}

TEST(Ulog, AppendedDataIsReadAfterACutOffMainPart) {
  test::TempDir dir;
  test::UlogBuilder b;
  b.format("t:uint64_t timestamp;float v;");
  b.subscribe(0, 0, "t");
  b.data(0, u64(1) + bytes_of(1.0f));
  b.data(0, u64(2) + bytes_of(2.0f));
  b.bytes().resize(b.size() - 3);  // the main log stopped mid-message
  b.start_appended_data();
  b.data(0, u64(3) + bytes_of(3.0f));
  b.message('X', "unknown type: skipped");
  b.write(dir / "a.ulg");
  UlogReader reader(dir / "a.ulg");
  EXPECT_TRUE(reader.has_appended_data());
  UlogMessage m;
  std::vector<std::int64_t> times;
  while (reader.next(m)) {
    if (m.kind == UlogMessage::Kind::data) times.push_back(m.timestamp_us);
  }
  EXPECT_EQ(times, (std::vector<std::int64_t>{1, 3}));
  EXPECT_EQ(reader.unknown_messages(), 1);
  EXPECT_TRUE(reader.truncation().empty());
}

/// The error of reading the whole log `b` writes; empty when it reads.
std::string read_error(test::UlogBuilder& b) {
  test::TempDir dir;
  b.write(dir / "d.ulg");
  try {
    UlogReader reader(dir / "d.ulg");
    UlogMessage m;
    while (reader.next(m)) {}
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

TEST(Ulog, TimesRunningBackAreSkippedAndNarrowTimestampsUnwrapped) {
  test::TempDir dir;
  test::UlogBuilder b;
  b.format("t:uint64_t timestamp;float v;").format("n:uint16_t timestamp;float v;");
  b.subscribe(0, 0, "t").subscribe(1, 0, "n");
  b.data(0, u64(5) + bytes_of(1.0f)).data(0, u64(4) + bytes_of(2.0f)).data(0, u64(6) + bytes_of(3.0f));
  for (const std::uint16_t t : {65000, 65500, 100, 600}) b.data(1, bytes_of(t) + bytes_of(0.0f));  // wraps once
  b.write(dir / "t.ulg");
  UlogReader reader(dir / "t.ulg");
  UlogMessage m;
  std::vector<std::int64_t> t64, t16;
  while (reader.next(m)) {
    if (m.kind != UlogMessage::Kind::data) continue;
    (m.subscription->msg_id == 0 ? t64 : t16).push_back(m.timestamp_us);
  }
  EXPECT_EQ(t64, (std::vector<std::int64_t>{5, 6}));
  EXPECT_EQ(t16, (std::vector<std::int64_t>{65000, 65500, 65636, 66136}));
  EXPECT_EQ(reader.out_of_order_messages(), 1);
}

TEST(Ulog, FormatsThatExpandWithoutEndAreRefusedQuickly) {
  {
    // Wrappers of a 60,000-field format, each subscribed: the fields would run into gigabytes.
    test::UlogBuilder b;
    b.format("big:uint64_t timestamp;uint8_t[60000] bytes;");
    for (int i = 0; i < 20; ++i) {
      std::string name(1, 'w');
      name.append(std::to_string(i));
      std::string text = name;
      text.append(":uint64_t timestamp;big inner;");
      b.format(text).subscribe(static_cast<std::uint16_t>(i), 0, name);
    }
    EXPECT_NE(read_error(b).find("expand to more than"), std::string::npos);
  }
  {
    // Arrays of a nested type that holds only padding have no fields to name: nothing to do.
    test::UlogBuilder b;
    b.format("pad:uint8_t[4] _padding0;");
    b.format("p1:pad[8000] a;").format("p2:p1[2] b;").format("top:uint64_t timestamp;p2 c;").subscribe(0, 0, "top");
    b.data(0, u64(1) + std::string(64000, '\0'));
    EXPECT_EQ(read_error(b), "");
  }
}

/// A small flight log as recent PX4 writes it (GPS altitude as `altitude_msl_m`), with a
/// NaN and a zero quaternion among the attitudes.
test::UlogBuilder recent_px4_log(int fix_type, float home_alt_m = 100.0f) {
  test::UlogBuilder b;
  b.format("vehicle_attitude:uint64_t timestamp;float[4] q;");
  b.format("airspeed_validated:uint64_t timestamp;float true_airspeed_m_s;");
  b.format("sensor_combined:uint64_t timestamp;float[3] gyro_rad;float[3] accelerometer_m_s2;");
  b.format("vehicle_gps_position:uint64_t timestamp;double altitude_msl_m;uint8_t fix_type;uint8_t[7] _padding0;");
  b.format("home_position:uint64_t timestamp;float alt;");
  b.subscribe(0, 0, "vehicle_attitude").subscribe(1, 0, "airspeed_validated").subscribe(2, 0, "sensor_combined");
  b.subscribe(3, 0, "vehicle_gps_position").subscribe(4, 0, "home_position");
  b.data(4, u64(500) + bytes_of(home_alt_m));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::uint64_t k = 0; k < 10; ++k) {
    const std::uint64_t t = 1'000 + 100'000 * k;
    const float q0 = k == 3 ? nan : k == 4 ? 0.0f : 1.0f;
    b.data(0, u64(t) + bytes_of(q0) + bytes_of(0.0f) + bytes_of(0.0f) + bytes_of(0.0f));
    b.data(1, u64(t) + bytes_of(20.0f + static_cast<float>(k)));
    b.data(2, u64(t) + std::string(24, '\0'));
    b.data(3, u64(t) + bytes_of(150.0 + static_cast<double>(k)) + bytes_of(static_cast<std::uint8_t>(fix_type)));
  }
  return b;
}

TEST(Ulog, TheMappingSkipsWhatIsNoRotationAndReadsRecentGpsAltitudes) {
  test::TempDir dir;
  recent_px4_log(6).write(dir / "rtk.ulg");
  const UlogFlight flight = read_ulog_flight(dir / "rtk.ulg");
  EXPECT_EQ(flight.logs.telemetry.size(), 8u);  // 10 attitudes, a NaN and a zero one skipped
  for (const auto& s : flight.logs.telemetry) EXPECT_EQ(s.roll, 0.0);
  EXPECT_EQ(flight.truth_source, UlogTruthSource::rtk);
  ASSERT_EQ(flight.logs.truth.size(), 10u);
  EXPECT_DOUBLE_EQ(flight.logs.truth[2].altitude, 52.0);  // 152 m above sea level, home at 100 m
  recent_px4_log(3).write(dir / "no_rtk.ulg");
  EXPECT_TRUE(read_ulog_flight(dir / "no_rtk.ulg").logs.truth.empty());
  UlogMapping rtk;
  rtk.truth = UlogTruthSource::rtk;
  EXPECT_NE(test::error_of([&] { read_ulog_flight(dir / "no_rtk.ulg", rtk); }).find("none of the 10"),
            std::string::npos);
}

TEST(Ulog, TheEkfsGyroBiasComesOffSensorCombinedsRates) {
  test::UlogBuilder b;
  b.format("vehicle_attitude:uint64_t timestamp;float[4] q;");
  b.format("airspeed_validated:uint64_t timestamp;float true_airspeed_m_s;");
  b.format("sensor_combined:uint64_t timestamp;float[3] gyro_rad;float[3] accelerometer_m_s2;");
  b.format("estimator_sensor_bias:uint64_t timestamp;float[3] gyro_bias;float[3] accel_bias;");
  b.subscribe(0, 0, "vehicle_attitude").subscribe(1, 0, "airspeed_validated").subscribe(2, 0, "sensor_combined");
  b.subscribe(3, 0, "estimator_sensor_bias");
  const auto bias = [&](std::uint64_t t, float x, float y, float z) {
    b.data(3, u64(t) + bytes_of(x) + bytes_of(y) + bytes_of(z) + std::string(12, '\0'));
  };
  bias(101'000, 0.01f, -0.02f, 0.03f);
  bias(301'000, std::numeric_limits<float>::quiet_NaN(), 0, 0);  // damage: left out
  bias(401'000, 2.0f, 0, 0);                                     // no bias an EKF keeps
  for (std::uint64_t k = 0; k < 10; ++k) {
    const std::uint64_t t = 1'000 + 100'000 * k;
    b.data(0, u64(t) + bytes_of(1.0f) + bytes_of(0.0f) + bytes_of(0.0f) + bytes_of(0.0f));
    b.data(1, u64(t) + bytes_of(20.0f));
    b.data(2, u64(t) + bytes_of(0.1f) + bytes_of(0.2f) + bytes_of(0.3f) + std::string(12, '\0'));
  }
  bias(701'000, 0.03f, 0.0f, 0.03f);
  test::TempDir dir;
  b.write(dir / "bias.ulg");
  const UlogFlight flight = read_ulog_flight(dir / "bias.ulg");
  EXPECT_EQ(flight.gyro_bias_samples, 2);
  EXPECT_NEAR(flight.mean_gyro_bias[0], 0.02, 1e-7);
  ASSERT_EQ(flight.logs.imu.size(), 10u);
  const auto expect_rates = [&](std::size_t k, double bx, double by, double bz) {
    EXPECT_NEAR(flight.logs.imu[k].gx, 0.1 - bx, 1e-7) << k;
    EXPECT_NEAR(flight.logs.imu[k].gy, 0.2 - by, 1e-7) << k;
    EXPECT_NEAR(flight.logs.imu[k].gz, 0.3 - bz, 1e-7) << k;
  };
  expect_rates(0, 0.01, -0.02, 0.03);  // before the first bias: held
  expect_rates(1, 0.01, -0.02, 0.03);
  expect_rates(4, 0.01 + 0.02 * 3 / 6, -0.02 + 0.02 * 3 / 6, 0.03);  // halfway between the two
  expect_rates(9, 0.03, 0.0, 0.03);                                  // after the last: held
  // Not subtracted when asked not to, nor from a topic PX4 has corrected already.
  UlogMapping raw;
  raw.gyro_bias_topic = "";
  const UlogFlight as_logged = read_ulog_flight(dir / "bias.ulg", raw);
  EXPECT_EQ(as_logged.gyro_bias_samples, 0);
  EXPECT_NEAR(as_logged.logs.imu[4].gx, 0.1, 1e-7);
}

TEST(Ulog, AirspeedIsNotInterpolatedAcrossADropout) {
  // Attitude every 100 ms for 10 s, airspeed the same but for a 6 s dropout.
  test::UlogBuilder b;
  b.format("vehicle_attitude:uint64_t timestamp;float[4] q;");
  b.format("airspeed_validated:uint64_t timestamp;float true_airspeed_m_s;");
  b.format("sensor_combined:uint64_t timestamp;float[3] gyro_rad;float[3] accelerometer_m_s2;");
  b.subscribe(0, 0, "vehicle_attitude").subscribe(1, 0, "airspeed_validated").subscribe(2, 0, "sensor_combined");
  for (std::uint64_t k = 0; k <= 100; ++k) {
    const std::uint64_t t = 1'000'000 + 100'000 * k;
    b.data(0, u64(t) + bytes_of(1.0f) + bytes_of(0.0f) + bytes_of(0.0f) + bytes_of(0.0f));
    if (k <= 20 || k >= 81) b.data(1, u64(t) + bytes_of(20.0f));
    b.data(2, u64(t) + std::string(24, '\0'));
  }
  test::TempDir dir;
  b.write(dir / "gap.ulg");
  const UlogFlight flight = read_ulog_flight(dir / "gap.ulg");
  ASSERT_EQ(flight.logs.telemetry.size(), 21u + 20u);  // the 60 attitudes inside the dropout have no airspeed
  EXPECT_EQ(flight.logs.telemetry[20].t, 3'000'000);
  EXPECT_EQ(flight.logs.telemetry[21].t, 9'100'000);
  UlogMapping bridging;
  bridging.max_gap_us = 7'000'000;
  EXPECT_EQ(read_ulog_flight(dir / "gap.ulg", bridging).logs.telemetry.size(), 101u);
}

TEST(Ulog, EachTopicOfTheMappingCanNameItsInstance) {
  // Two airspeed sensors (instances 0 and 1), one attitude and one IMU (instance 0).
  test::UlogBuilder b;
  b.format("vehicle_attitude:uint64_t timestamp;float[4] q;");
  b.format("airspeed_validated:uint64_t timestamp;float true_airspeed_m_s;");
  b.format("sensor_combined:uint64_t timestamp;float[3] gyro_rad;float[3] accelerometer_m_s2;");
  b.subscribe(0, 0, "vehicle_attitude").subscribe(1, 0, "airspeed_validated").subscribe(2, 0, "sensor_combined");
  b.subscribe(3, 1, "airspeed_validated");
  for (std::uint64_t k = 0; k < 5; ++k) {
    const std::uint64_t t = 1'000'000 + 100'000 * k;
    b.data(0, u64(t) + bytes_of(1.0f) + bytes_of(0.0f) + bytes_of(0.0f) + bytes_of(0.0f));
    b.data(1, u64(t) + bytes_of(20.0f));
    b.data(3, u64(t) + bytes_of(30.0f));
    b.data(2, u64(t) + std::string(24, '\0'));
  }
  b.message('X', "a type the format does not define");
  test::TempDir dir;
  b.write(dir / "two.ulg");
  const UlogFlight first = read_ulog_flight(dir / "two.ulg");
  EXPECT_EQ(first.logs.telemetry.at(2).airspeed, 20.0);
  EXPECT_EQ(first.unknown_messages, 1);
  ASSERT_EQ(ulog_warnings(first).size(), 1u);
  EXPECT_EQ(ulog_warnings(first)[0],
            "1 messages of a type the ULog format does not define skipped (a newer logger, or damage)");
  UlogMapping second;
  second.airspeed_topic = "airspeed_validated:1";
  const UlogFlight flight = read_ulog_flight(dir / "two.ulg", second);
  ASSERT_EQ(flight.logs.telemetry.size(), 5u);
  EXPECT_EQ(flight.logs.telemetry[2].airspeed, 30.0);
  EXPECT_EQ(flight.logs.imu.size(), 5u);  // the others still instance 0
  UlogMapping all_second;
  all_second.instance = 1;
  EXPECT_NE(test::error_of([&] {
              read_ulog_flight(dir / "two.ulg", all_second);
            }).find("no topic 'sensor_combined' (instance 1) for the IMU"),
            std::string::npos);
  for (const char* bad : {"airspeed_validated:", "airspeed_validated:256", "airspeed_validated:x", ":1"}) {
    second.airspeed_topic = bad;
    EXPECT_THROW(read_ulog_flight(dir / "two.ulg", second), ConfigError) << bad;
  }
}

TEST(Ulog, DamageIsAnErrorAtItsByteOffset) {
  const auto base = [] {
    test::UlogBuilder b;
    b.format("t:uint64_t timestamp;float v;");
    b.subscribe(0, 0, "t");
    return b;
  };
  {
    auto b = base();
    const std::size_t at = b.size();
    b.data(5, u64(1) + bytes_of(1.0f));
    EXPECT_NE(read_error(b).find("byte " + std::to_string(at) + ": data for message id 5, never subscribed"),
              std::string::npos);
  }
  {
    auto b = base();
    b.data(0, u64(1));
    EXPECT_NE(read_error(b).find("holds 8 bytes, its format 12"), std::string::npos);
  }
  {
    auto b = base();
    b.message('S', "not-sync");
    EXPECT_NE(read_error(b).find("damaged sync message"), std::string::npos);
  }
  {
    test::UlogBuilder b;
    b.format("a:uint64_t timestamp;b inner;").format("b:a outer;").subscribe(0, 0, "a");
    EXPECT_NE(read_error(b).find("nests itself"), std::string::npos);
  }
  {
    test::UlogBuilder b;
    b.format("a:uint64_t timestamp;c inner;").subscribe(0, 0, "a");
    EXPECT_NE(read_error(b).find("format 'c' is not defined"), std::string::npos);
  }
  {
    test::UlogBuilder b;
    b.format("a:uint64_t timestamp;float[x] v;");
    EXPECT_NE(read_error(b).find("bad field"), std::string::npos);
  }
  {
    test::UlogBuilder b;
    b.format("a:float v;").subscribe(0, 0, "a");
    EXPECT_NE(read_error(b).find("no unsigned timestamp"), std::string::npos);
  }
  {
    test::UlogBuilder b;
    b.bytes()[b.flag_bits_at() + 3 + 8] = 2;  // an incompatible flag we do not know
    EXPECT_NE(read_error(b).find("incompatible flags"), std::string::npos);
  }
  {
    test::UlogBuilder b;
    b.bytes()[0] = 'X';
    EXPECT_NE(read_error(b).find("byte 0: not a ULog file"), std::string::npos);
  }
  {
    // Exponential nesting is computed once per format, not once per path.
    test::UlogBuilder b;
    for (int i = 0; i < 30; ++i) {
      // f<i>:f<i+1> a;f<i+1> b; (appended: GCC 12 warns falsely on "f" + std::string)
      std::string text(1, 'f'), inner(1, 'f');
      inner.append(std::to_string(i + 1));
      text.append(std::to_string(i)).append(":").append(inner).append(" a;").append(inner).append(" b;");
      b.format(text);
    }
    b.format("f30:uint8_t x;").format("top:uint64_t timestamp;f0 deep;").subscribe(0, 0, "top");
    EXPECT_NE(read_error(b).find("larger than a message"), std::string::npos);
  }
}

TEST(Ulog, WhatIsNoULogIsSaidSo) {
  test::TempDir dir;
  // A character device named .ulg: /dev/zero would seek to 0 and read zeros forever.
  std::filesystem::create_symlink("/dev/zero", dir / "zero.ulg");
  std::string error = test::error_of([&] { UlogReader r(dir / "zero.ulg"); });
  EXPECT_NE(error.find("zero.ulg: a character device, not a ULog file"), std::string::npos) << error;
  // A short file that does not start as a ULog is no short ULog.
  error = test::error_of([&] { UlogReader r(dir.write("t.ulg", "t,x,y,p\n")); });
  EXPECT_NE(error.find("byte 0: not a ULog file (bad magic"), std::string::npos) << error;
  error = test::error_of([&] { UlogReader r(dir.write("e.ulg", "")); });
  EXPECT_NE(error.find("empty"), std::string::npos) << error;
  error = test::error_of([&] { UlogReader r(dir.write("h.ulg", std::string("ULog\x01\x12\x35\x01", 8))); });
  EXPECT_NE(error.find("too short for a ULog file"), std::string::npos) << error;
}

TEST(Ulog, AFormatNoSubscriptionUsesIsCheckedToo) {
  const auto with_data = [](test::UlogBuilder& b) {
    b.subscribe(0, 0, "t");
    b.data(0, u64(2000) + bytes_of(1.0f));
  };
  // Formats beside the subscribed 't', and the error the first of them must give at its offset.
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"A:A a;"}, "format 'A' nests itself"},
      {{"x:uint8_t k;y inner;", "y:x outer;"}, "format 'x' nests itself"},  // a circle: named at its first format
      {{"unused:uint64_t timestamp;no_such_type x;"}, "format 'unused': format 'no_such_type' is not defined"},
  };
  for (const auto& [formats, message] : cases) {
    test::UlogBuilder b;
    b.format("t:uint64_t timestamp;float v;");
    const std::size_t at = b.size();
    for (const std::string& f : formats) b.format(f);
    with_data(b);
    const std::string error = read_error(b);
    EXPECT_NE(error.find("byte " + std::to_string(at) + ": " + message), std::string::npos) << error;
  }
  {
    // Nesting deeper than 32 levels, unused, is refused as a subscribed one is.
    test::UlogBuilder b;
    b.format("t:uint64_t timestamp;float v;");
    for (int i = 0; i < 40; ++i) {
      std::string text(1, 'n'), inner(1, 'n');
      text.append(std::to_string(i)).append(":");
      inner.append(std::to_string(i + 1));
      b.format(i == 39 ? text + "uint8_t x;" : text + inner + " x;");
    }
    with_data(b);
    EXPECT_NE(read_error(b).find("nests too deep"), std::string::npos) << read_error(b);
  }
  {
    // A format in the data section (the format puts them in the definitions) is checked as it
    // comes.
    test::UlogBuilder b;
    b.format("t:uint64_t timestamp;float v;");
    with_data(b);
    const std::size_t at = b.size();
    b.format("late:late x;");
    EXPECT_NE(read_error(b).find("byte " + std::to_string(at) + ": format 'late' nests itself"), std::string::npos)
        << read_error(b);
  }
}

TEST(Ulog, ALogEndingInItsDefinitionsMayLackTheFormatsItsFormatsNest) {
  // PX4 writes a format before the formats it nests: a log cut between them is no damage (it
  // has no data to read), but a format that nests itself is.
  test::UlogBuilder b;
  b.format("t:uint64_t timestamp;vec3 v;");
  test::TempDir dir;
  b.write(dir / "cut.ulg");
  EXPECT_NO_THROW(UlogReader(dir / "cut.ulg"));
  b.format("A:A a;");
  b.write(dir / "self.ulg");
  EXPECT_NE(test::error_of([&] { UlogReader r(dir / "self.ulg"); }).find("format 'A' nests itself"), std::string::npos);
}

TEST(Ulog, TimeJumpingYearsAheadIsSkippedAndCounted) {
  constexpr std::uint64_t year_us = 365ull * 24 * 3600 * 1'000'000;
  test::UlogBuilder b;
  b.format("t:uint64_t timestamp;float v;");
  b.subscribe(0, 0, "t").subscribe(1, 0, "t");
  b.data(0, u64(2'000) + bytes_of(1.0f)).data(0, u64(3'000) + bytes_of(2.0f));
  b.data(0, u64(3'000 + 3 * year_us) + bytes_of(3.0f));  // a damaged timestamp
  b.data(0, u64(4'000) + bytes_of(4.0f));
  b.data(1, u64(2 * year_us) + bytes_of(5.0f));  // its topic's first, years after the log's start
  b.data(1, u64(5'000) + bytes_of(6.0f));
  b.data(1, u64(5'000 + 20ull * 3600 * 1'000'000) + bytes_of(7.0f));  // 20 hours on: a long log
  test::TempDir dir;
  b.write(dir / "j.ulg");
  UlogReader reader(dir / "j.ulg");
  UlogMessage m;
  std::vector<std::int64_t> t0, t1;
  while (reader.next(m)) {
    if (m.kind == UlogMessage::Kind::data) (m.subscription->msg_id == 0 ? t0 : t1).push_back(m.timestamp_us);
  }
  EXPECT_EQ(t0, (std::vector<std::int64_t>{2'000, 3'000, 4'000}));
  EXPECT_EQ(t1, (std::vector<std::int64_t>{5'000, 5'000 + 20ll * 3600 * 1'000'000}));
  EXPECT_EQ(reader.out_of_order_messages(), 0);
  EXPECT_EQ(reader.time_jump_messages(), 2);
  const UlogInfo info = describe_ulog(dir / "j.ulg");
  EXPECT_EQ(info.last_us, 5'000 + 20ll * 3600 * 1'000'000);
  EXPECT_EQ(info.time_jumps, 2);
  EXPECT_NE(ulog_info_text("j.ulg", info).find("data skipped, time jumped a day ahead: 2"), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(ulog_info_json("j.ulg", info)).at("time_jumps"), 2);
}

TEST(Ulog, GpsAltitudesBeyondTheAtmosphereAreNoTruth) {
  test::TempDir dir;
  test::UlogBuilder b = recent_px4_log(6);
  // Two more GPS samples, damaged: 200 km above sea level and 2 km below it.
  b.data(3, u64(950'000) + bytes_of(2e5) + bytes_of(std::uint8_t{6}));
  b.data(3, u64(960'000) + bytes_of(-2e3) + bytes_of(std::uint8_t{6}));
  b.write(dir / "rtk.ulg");
  const UlogFlight flight = read_ulog_flight(dir / "rtk.ulg");
  EXPECT_EQ(flight.gps_samples, 12);
  ASSERT_EQ(flight.logs.truth.size(), 10u);
  for (const auto& s : flight.logs.truth) EXPECT_LT(std::abs(s.altitude), 100.0);
  EXPECT_EQ(flight.bad_altitudes, 2);
  EXPECT_EQ(flight.rtk_samples, 12);  // with an RTK fix, whatever their altitude
  const auto warnings = ulog_warnings(flight);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0], "2 GPS or home altitudes left out: not finite, or outside -1 km .. 100 km of sea level");
  // A home position beyond the atmosphere gives no ground altitude.
  recent_px4_log(6, 1e6f).write(dir / "home.ulg");
  try {
    read_ulog_flight(dir / "home.ulg");
    ADD_FAILURE() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no 'home_position' with a plausible altitude"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace evalt
