// AEDAT 3.1 (libcaer) through JaerAedatReader: hand-built packets decoded exactly, round trips,
// damage.
#include <gtest/gtest.h>

#include <limits>
#include <numbers>
#include <random>

#include "evalt/core/error.hpp"
#include "evalt/io/events/jaer_aedat.hpp"
#include "io/events/jaer_aedat_writer.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

using test::put_le32;
using test::put_le_float;
using test::put_packet_header;

// The polarity data word: x << 17 | y << 2 | polarity << 1 | valid.
std::uint32_t polarity_word(std::uint32_t x, std::uint32_t y, std::uint32_t on, std::uint32_t valid = 1) {
  return (x << 17) | (y << 2) | (on << 1) | valid;
}

// Packets for every case the reader handles, with their expected outcome in the test below.
std::string hand_built_packets() {
  std::string b;
  // 1: polarity, source 1, 8-byte events, overflow 0, capacity 3, number 3, valid 2.
  put_packet_header(b, 1, 1, 8, 0, 3, 3, 2);
  put_le32(b, 0x00140053u), put_le32(b, 1000);  // x 10 << 17, y 20 << 2, ON, valid
  put_le32(b, 0x00020004u), put_le32(b, 1001);  // x 1, y 1, valid bit 0: skipped
  put_le32(b, 0x02B2040Du), put_le32(b, 1002);  // x 345 << 17 = 0x02B20000, y 259 << 2 = 0x40C, OFF, valid
  // 2: IMU6, 36-byte events: info (valid), time, accel x, y, z (g), gyro x, y, z (deg/s), temperature.
  put_packet_header(b, 3, 1, 36, 0, 1, 1, 1);
  put_le32(b, 1u), put_le32(b, 1500);
  for (const float v : {0.0f, 0.5f, 1.0f, 90.0f, -45.0f, 0.0f, 30.0f}) put_le_float(b, v);
  // 3: a frame (type 2) of one 40-byte event: skipped and counted.
  put_packet_header(b, 2, 1, 40, 0, 1, 1, 1);
  b += std::string(40, '\0');
  // 4: polarity of source 2, not the header's first source: skipped and counted.
  put_packet_header(b, 1, 2, 8, 0, 1, 1, 1);
  put_le32(b, polarity_word(1, 1, 1)), put_le32(b, 1600);
  // 5: special: data word type 1 (timestamp reset) << 1 | valid = 0x3, at 2000 us.
  put_packet_header(b, 0, 1, 8, 0, 1, 1, 1);
  put_le32(b, 0x3u), put_le32(b, 2000);
  // 6: polarity with overflow 1: t = 1 << 31 | 5, then after the reset + 2000 us.
  put_packet_header(b, 1, 1, 8, 1, 1, 1, 1);
  put_le32(b, 0x3u), put_le32(b, 5);  // x 0, y 0, ON, valid
  // 7: polarity of capacity 2 holding 1 event; the unused slot is zeros.
  put_packet_header(b, 1, 1, 8, 1, 2, 1, 1);
  put_le32(b, 0x00020009u), put_le32(b, 6);  // x 1 << 17, y 2 << 2, OFF, valid
  b += std::string(8, '\0');
  return b;
}

const EventBuffer hand_built_events = {
    {1000, 10, 20, 1}, {1002, 345, 259, 0}, {2147485653, 0, 0, 1}, {2147485654, 1, 2, 0}};

TEST(JaerAedat31, DecodesHandBuiltPacketsExactly) {
  test::TempDir dir;
  const auto path = dir.write("h.aedat", test::aedat31_header("DAVIS346B") + hand_built_packets());
  JaerAedatReader reader(path);
  EXPECT_EQ(reader.version(), JaerAedatVersion::v3_1);
  EXPECT_EQ(reader.device(), "DAVIS346B");
  EXPECT_EQ(reader.resolution(), cv::Size(346, 260));
  EXPECT_EQ(read_all(reader), hand_built_events);
  const JaerAedatCounts& c = reader.counts();
  EXPECT_EQ(c.events, 4);
  EXPECT_EQ(c.on_events, 2);
  EXPECT_EQ(c.invalid, 1);
  EXPECT_EQ(c.frames, 1);
  EXPECT_EQ(c.other, 1);
  EXPECT_EQ(c.special, 1);
  EXPECT_EQ(c.timestamp_resets, 1);
  EXPECT_EQ(c.imu_samples, 1);
  EXPECT_EQ(c.packets, 7);
  const auto imu = reader.imu();
  ASSERT_EQ(imu.size(), 1u);
  EXPECT_EQ(imu[0].t, 1500);
  EXPECT_EQ(imu[0].ax, 0.0);
  EXPECT_DOUBLE_EQ(imu[0].ay, 0.5 * 9.81);
  EXPECT_DOUBLE_EQ(imu[0].az, 9.81);
  EXPECT_DOUBLE_EQ(imu[0].gx, std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(imu[0].gy, -std::numbers::pi / 4);
  EXPECT_EQ(imu[0].gz, 0.0);
  const JaerAedatInfo info = JaerAedatReader::describe(path);
  EXPECT_EQ(info.first_t, 1000);
  EXPECT_EQ(info.last_t, 2147485654);
  EXPECT_EQ(info.imu_first_t, 1500);
  EXPECT_EQ(info.resolution, cv::Size(346, 260));
}

TEST(JaerAedat31, RoundTripsEventsAndImuAcrossTheOverflow) {
  test::TempDir dir;
  std::mt19937 rng(3);
  EventBuffer events;
  std::vector<ImuSample> imu;
  std::int64_t t = (std::int64_t{1} << 31) - 1'000'000;
  for (int i = 0; i < 300'000; ++i) {
    t += static_cast<std::int64_t>(rng() % 13);
    events.push_back({t, static_cast<std::uint16_t>(rng() % 240), static_cast<std::uint16_t>(rng() % 180),
                      static_cast<std::uint8_t>(rng() & 1)});
    if (i % 500 == 0) imu.push_back({t, 0.1 * (i % 7), -0.2, 0.3, 9.81, -1.5, 0.25 * (i % 3)});
  }
  const auto path = dir.write("rt.aedat", test::aedat31_file("DAVIS240C", events, imu, 1000));
  JaerAedatReader reader(path, {.batch_size = 777});
  EXPECT_EQ(reader.resolution(), cv::Size(240, 180));
  EXPECT_EQ(read_all(reader), events);
  const auto got = reader.imu();
  ASSERT_EQ(got.size(), imu.size());
  for (std::size_t i = 0; i < imu.size(); ++i) {
    EXPECT_EQ(got[i].t, imu[i].t);
    EXPECT_NEAR(got[i].gx, imu[i].gx, 1e-6);
    EXPECT_NEAR(got[i].gz, imu[i].gz, 1e-6);
    EXPECT_NEAR(got[i].az, imu[i].az, 1e-5);
  }
}

// A file of `packets` after a DAVIS346 header; returns the InputError's position (-1: none).
std::int64_t error_at(const std::string& packets, JaerAedatReaderConfig config = {}, std::string* what = nullptr,
                      const std::string& header = test::aedat31_header("DAVIS346")) {
  test::TempDir dir;
  const auto path = dir.write("d.aedat", header + packets);
  try {
    JaerAedatReader reader(path, config);
    read_all(reader);
    (void)reader.imu();
  } catch (const InputError& e) {
    if (what != nullptr) *what = e.what();
    return e.position();
  }
  return -1;
}

TEST(JaerAedat31, RefusesDamagedPacketHeadersAtTheirOffset) {
  const auto h = static_cast<std::int64_t>(test::aedat31_header("DAVIS346").size());
  std::string p, what;
  put_packet_header(p, 1, 1, 8, 0, 1, 2, 1);  // number 2 > capacity 1
  EXPECT_EQ(error_at(p + std::string(16, '\0'), {}, &what), h);
  EXPECT_NE(what.find("capacity 1, number 2"), std::string::npos) << what;
  p.clear();
  put_packet_header(p, 1, 1, 16, 0, 1, 1, 1);  // polarity events of 16 bytes
  EXPECT_EQ(error_at(p + std::string(16, '\0')), h);
  p.clear();
  put_packet_header(p, 1, 1, 0, 0, 1, 1, 1);  // event size 0
  EXPECT_EQ(error_at(p), h);
  p.clear();
  put_packet_header(p, 1, 1, 8, -1, 1, 1, 1);  // negative overflow
  EXPECT_EQ(error_at(p + std::string(8, '\0')), h);
  p.clear();
  put_packet_header(p, 1, 1, 8, 0, 1, 1, 2);  // valid 2 > number 1
  EXPECT_EQ(error_at(p + std::string(8, '\0')), h);
  p.clear();
  put_packet_header(p, 2, 1, 1 << 24, 0, 1 << 20, 1 << 20, 0);  // a frame packet far past the end
  EXPECT_EQ(error_at(p, {}, &what), h);
  EXPECT_NE(what.find("truncated"), std::string::npos) << what;
  EXPECT_EQ(error_at(p, {.salvage = true}), -1);
}

TEST(JaerAedat31, RefusesBadEvents) {
  const auto h = static_cast<std::int64_t>(test::aedat31_header("DAVIS346").size());
  std::string p, what;
  put_packet_header(p, 1, 1, 8, 0, 2, 2, 2);
  put_le32(p, polarity_word(0, 0, 1)), put_le32(p, 1);
  put_le32(p, polarity_word(346, 0, 1)), put_le32(p, 2);  // one column beyond the sensor
  EXPECT_EQ(error_at(p, {}, &what), h + 28 + 8);
  EXPECT_NE(what.find("outside the 346x260 sensor"), std::string::npos) << what;
  p.clear();
  put_packet_header(p, 1, 1, 8, 0, 2, 2, 2);
  put_le32(p, polarity_word(0, 0, 1)), put_le32(p, 5000);
  put_le32(p, polarity_word(0, 0, 1)), put_le32(p, 3000);  // 2000 us back
  EXPECT_EQ(error_at(p, {}, &what), h + 28 + 8);
  EXPECT_NE(what.find("goes back 2000 us"), std::string::npos) << what;
  EXPECT_EQ(error_at(p, {.reorder_tolerance_us = 2000}), -1);
  p.clear();
  put_packet_header(p, 1, 1, 8, 0, 1, 1, 1);
  put_le32(p, polarity_word(0, 0, 1)), put_le32(p, 0x80000000u);  // a negative 32-bit time
  EXPECT_EQ(error_at(p), h + 28);
  p.clear();
  put_packet_header(p, 3, 1, 36, 0, 1, 1, 1);
  put_le32(p, 1u), put_le32(p, 7);
  for (const float v : {0.0f, 0.0f, std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f, 0.0f, 20.0f})
    put_le_float(p, v);
  EXPECT_EQ(error_at(p, {}, &what), h + 28);
  EXPECT_NE(what.find("IMU"), std::string::npos) << what;
}

TEST(JaerAedat31, TakesGeometryFromTheDeviceTheHeaderOrTheConfig) {
  std::string p, what;
  put_packet_header(p, 1, 1, 8, 0, 1, 1, 1);
  put_le32(p, polarity_word(300, 100, 1)), put_le32(p, 1);
  const std::string unknown = test::aedat31_header("FOO");
  EXPECT_EQ(error_at(p, {}, &what, unknown), static_cast<std::int64_t>(unknown.find("#Source")));
  EXPECT_NE(what.find("'FOO'"), std::string::npos) << what;
  EXPECT_EQ(error_at(p, {.resolution = {640, 480}}, nullptr, unknown), -1);
  EXPECT_EQ(error_at(p, {.chip = JaerChip::davis346}, nullptr, unknown), -1);
  EXPECT_GE(error_at(p, {.chip = JaerChip::davis240}, nullptr, unknown), 0);  // x 300 beyond 240
  // A configuration dump in the header declares the size.
  std::string declared = test::aedat31_header("FOO");
  declared.insert(
      declared.find("#!END"),
      "# <attr key=\"dvsSizeX\" type=\"short\">320</attr>\r\n# <attr key=\"dvsSizeY\" type=\"short\">240</attr>\r\n");
  EXPECT_EQ(error_at(p, {}, nullptr, declared), -1);
  // A declared size beyond what an event's 15-bit x holds is refused at its line.
  std::string huge = test::aedat31_header("FOO");
  const std::string line = "# <attr key=\"dvsSizeX\" type=\"short\">99999</attr>\r\n";
  huge.insert(huge.find("#!END"), line + "# <attr key=\"dvsSizeY\" type=\"short\">240</attr>\r\n");
  EXPECT_EQ(error_at(p, {}, &what, huge), static_cast<std::int64_t>(huge.find(line)));
  EXPECT_NE(what.find("dvsSizeX 99999"), std::string::npos) << what;
  // No source line: any source's events, in the configured size.
  const std::string sourceless = test::aedat31_header("");
  EXPECT_GE(error_at(p, {}, nullptr, sourceless), 0);
  EXPECT_EQ(error_at(p, {.resolution = {346, 260}}, nullptr, sourceless), -1);
}

TEST(JaerAedat31, RefusesBadHeaders) {
  std::string p;
  for (const std::string& header :
       {std::string("#!AER-DAT3.1\r\n#Format: SerializedTS\r\n#Source 1: DAVIS346\r\n#!END-HEADER\r\n"),
        std::string("#!AER-DAT3.1\r\n#Format: RAW\r\n#Source 1: DAVIS346\r\n"),  // never ended
        std::string("#!AER-DAT3.1\r\n#Format: RAW\r\n#Source x: DAVIS346\r\n#!END-HEADER\r\n"),
        std::string("#!AER-DAT3.1\r\n#Format: RAW\r\n#Source 1: DAVIS346\r\nxx#!END-HEADER\r\n")}) {
    EXPECT_GE(error_at(p, {}, nullptr, header), 0) << header;
  }
}

TEST(JaerAedat31, SalvageReadsTheWholeEventsOfACutPacketAndSaysWhere) {
  test::TempDir dir;
  const std::string header = test::aedat31_header("DAVIS346");
  // Cut inside the third event of the first packet (28-byte header, then 8 bytes per event).
  const std::string cut = (header + hand_built_packets()).substr(0, header.size() + 28 + 8 * 2 + 3);
  const auto path = dir.write("c.aedat", cut);
  std::string what;
  EXPECT_EQ(error_at(cut.substr(header.size()), {}, &what), static_cast<std::int64_t>(header.size()));
  EXPECT_NE(what.find("truncated file"), std::string::npos) << what;
  JaerAedatReader reader(path, {.salvage = true});
  EXPECT_EQ(read_all(reader), (EventBuffer{hand_built_events[0]}));  // the second is invalid
  EXPECT_EQ(reader.counts().invalid, 1);
  EXPECT_EQ(reader.salvage_summary().rfind("byte " + std::to_string(header.size()) + ": truncated file: ", 0), 0u)
      << reader.salvage_summary();
  EXPECT_EQ(JaerAedatReader::describe(path, {.salvage = true}).salvaged, reader.salvage_summary());
}

// Cut at every byte: a cut inside the header or a packet is an InputError (salvaging: the
// events before it); a cut between packets reads the events before it.
TEST(JaerAedat31, SurvivesTruncationAtEveryByte) {
  test::TempDir dir;
  const std::string header = test::aedat31_header("DAVIS346");
  const std::string full = header + hand_built_packets();
  for (std::size_t cut = 0; cut < full.size(); ++cut) {
    const auto path = dir.write("t.aedat", full.substr(0, cut));
    for (const bool salvage : {false, true}) {
      try {
        JaerAedatReader reader(path, {.salvage = salvage});
        const EventBuffer got = read_all(reader);
        (void)reader.imu();
        (void)JaerAedatReader::describe(path, {.salvage = salvage});
        ASSERT_GE(cut, header.size()) << cut;
        ASSERT_TRUE(salvage || reader.salvage_summary().empty());
        ASSERT_LE(got.size(), hand_built_events.size());
        EXPECT_TRUE(std::equal(got.begin(), got.end(), hand_built_events.begin())) << cut;
      } catch (const InputError& e) {
        EXPECT_TRUE(cut < header.size() || !salvage) << cut << ": " << e.what();
      }
    }
  }
}

}  // namespace
}  // namespace evalt
