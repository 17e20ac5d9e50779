// AEDAT 2.0 (jAER) through JaerAedatReader: hand-built files decoded exactly, round trips, damage.
#include "evalt/io/events/jaer_aedat.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "evalt/core/error.hpp"
#include "io/events/jaer_aedat_writer.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

using test::put_be32;

const std::string davis240 = "eu.seebetter.ini.chips.davis.DAVIS240C";
const std::string davis346 = "eu.seebetter.ini.chips.davis.Davis346B";

// Records of (address, timestamp), each big-endian.
std::string bytes_of(std::initializer_list<std::pair<std::uint32_t, std::uint32_t>> records) {
  std::string out;
  for (const auto& [address, t] : records) put_be32(out, address), put_be32(out, t);
  return out;
}

std::vector<std::uint8_t> prefix(const std::string& s) { return {s.begin(), s.end()}; }

// The reader's scale for jAER's defaults: 32.8 counts per deg/s, 4096 counts per g.
double gyro(int counts) { return counts * (std::numbers::pi / 180.0 / 32.8); }
double accel(int counts) { return counts * (9.81 / 4096.0); }

TEST(JaerAedat2, DecodesAHandBuiltDavis240FileExactly) {
  test::TempDir dir;
  // Each record: big-endian address word, then timestamp word (us).
  const std::string body = bytes_of({
      // DVS ON: raw y 20 << 22 = 0x05000000, raw x 10 << 12 = 0x0000A000, polarity bit 11 = 0x800.
      {0x0500A800u, 100},
      // DVS OFF at raw (0, 0): evalt's (239, 179), the bottom-right corner of the image.
      {0x00000000u, 150},
      // APS signal read: bit 31, raw y 5 << 22, raw x 6 << 12, read 01 in bits 11-10, ADC 512.
      {0x81406600u, 155},
      // External input: bit 31 clear, bits 11-10 = 01.
      {0x00000400u, 160},
      // IMU run at t = 200: bit 31 | type << 28 | count << 12 | 0xC00.
      {0x81000C00u, 200},  // type 0, accel x, count 4096 (0x1000): 1 g
      {0x9F000C00u, 200},  // type 1, accel y, count -4096 (0xF000): -1 g
      {0xA0800C00u, 200},  // type 2, accel z, count 2048 (0x0800): 0.5 g
      {0xB0154C00u, 200},  // type 3, temperature, count 340 (0x0154)
      {0xC0148C00u, 200},  // type 4, gyro x, count 328 (0x0148): 10 deg/s
      {0xDFEB8C00u, 200},  // type 5, gyro y, count -328 (0xFEB8): -10 deg/s
      {0xE0000C00u, 200},  // type 6, gyro z, count 0
      // DVS ON at raw (239, 179): y 179 << 22 = 0x2CC00000, x 239 << 12 = 0x000EF000, bit 11.
      {0x2CCEF800u, 300},
  });
  const auto path = dir.write("davis240.aedat", test::aedat2_header(davis240) + body);
  JaerAedatReader reader(path);
  EXPECT_EQ(reader.version(), JaerAedatVersion::v2_0);
  EXPECT_EQ(reader.device(), davis240);
  EXPECT_EQ(reader.resolution(), cv::Size(240, 180));
  const EventBuffer events = read_all(reader);
  const EventBuffer expected = {{100, 229, 159, 1}, {150, 239, 179, 0}, {300, 0, 0, 1}};
  EXPECT_EQ(events, expected);
  EXPECT_EQ(reader.counts().events, 3);
  EXPECT_EQ(reader.counts().on_events, 2);
  EXPECT_EQ(reader.counts().aps_samples, 1);
  EXPECT_EQ(reader.counts().special, 1);
  EXPECT_EQ(reader.counts().imu_samples, 1);
  EXPECT_EQ(reader.counts().imu_incomplete, 0);
  const auto imu = reader.imu();
  ASSERT_EQ(imu.size(), 1u);
  EXPECT_EQ(imu[0].t, 200);
  EXPECT_DOUBLE_EQ(imu[0].ax, 9.81);
  EXPECT_DOUBLE_EQ(imu[0].ay, -9.81);
  EXPECT_DOUBLE_EQ(imu[0].az, 4.905);
  EXPECT_NEAR(imu[0].gx, 10 * std::numbers::pi / 180, 1e-12);
  EXPECT_NEAR(imu[0].gy, -10 * std::numbers::pi / 180, 1e-12);
  EXPECT_EQ(imu[0].gz, 0.0);
}

TEST(JaerAedat2, DecodesAHandBuiltDavis346FileWithImuAcrossTheTimestampWrap) {
  test::TempDir dir;
  const std::string body = bytes_of({
      // raw (345, 259): y 259 << 22 = 0x40C00000, x 345 << 12 = 0x00159000; OFF. evalt (0, 0).
      {0x40D59000u, 0x7FFFFFF0u},
      // raw (0, 259) ON: 0x40C00800, 32 us later, past 2^31: the counter reads negative.
      {0x40C00800u, 0x80000010u},
      // raw (100, 0) OFF at the same time: x 100 << 12 = 0x00064000. evalt (245, 259).
      {0x00064000u, 0x80000010u},
      // An IMU run at the same time: bit 31 | type << 28 | count << 12 | 0xC00.
      {0x80000C00u, 0x80000010u},  // type 0, accel x, count 0
      {0x90000C00u, 0x80000010u},  // type 1, accel y, count 0
      {0xA1000C00u, 0x80000010u},  // type 2, accel z, count 4096 (0x1000): 1 g
      {0xB0000C00u, 0x80000010u},  // type 3, temperature, count 0
      {0xC0000C00u, 0x80000010u},  // type 4, gyro x, count 0
      {0xD0020C00u, 0x80000010u},  // type 5, gyro y, count 32 (0x0020)
      {0xE8000C00u, 0x80000010u},  // type 6, gyro z, count -32768 (0x8000): the most negative
  });
  const auto path = dir.write("davis346.aedat", test::aedat2_header(davis346) + body);
  JaerAedatReader reader(path);
  EXPECT_EQ(reader.resolution(), cv::Size(346, 260));
  const EventBuffer expected = {{2147483632, 0, 0, 0}, {2147483664, 345, 0, 1}, {2147483664, 245, 259, 0}};
  EXPECT_EQ(read_all(reader), expected);
  const auto imu = reader.imu();
  ASSERT_EQ(imu.size(), 1u);
  EXPECT_EQ(imu[0].t, 2147483664);
  EXPECT_EQ(imu[0].ax, 0.0);
  EXPECT_DOUBLE_EQ(imu[0].az, 9.81);
  EXPECT_EQ(imu[0].gx, 0.0);
  EXPECT_DOUBLE_EQ(imu[0].gy, gyro(32));
  EXPECT_DOUBLE_EQ(imu[0].gz, gyro(-32768));
  EXPECT_NEAR(imu[0].gz, -32768 / 32.8 * std::numbers::pi / 180, 1e-9);
  const JaerAedatInfo info = JaerAedatReader::describe(path);
  EXPECT_EQ(info.imu_first_t, 2147483664);
  EXPECT_EQ(info.counts.imu_samples, 1);
  EXPECT_EQ(info.first_t, 2147483632);
  EXPECT_EQ(info.last_t, 2147483664);
  EXPECT_EQ(info.counts.events, 3);
}

TEST(JaerAedat2, RoundTripsBothLayoutsWithImu) {
  test::TempDir dir;
  for (const auto& [chip, sensor] :
       {std::pair{davis240, cv::Size(240, 180)}, std::pair{davis346, cv::Size(346, 260)}}) {
    std::mt19937 rng(7);
    EventBuffer events;
    std::int64_t t = 2'147'000'000;  // crosses the 32-bit wrap
    for (int i = 0; i < 200'000; ++i) {
      t += static_cast<std::int64_t>(rng() % 20);
      events.push_back({t, static_cast<std::uint16_t>(rng() % sensor.width),
                        static_cast<std::uint16_t>(rng() % sensor.height), static_cast<std::uint8_t>(rng() & 1)});
    }
    std::vector<test::Aedat2Imu> imu;
    for (std::int64_t ti = events.front().t; ti < events.back().t; ti += 1000) {
      test::Aedat2Imu s;
      s.t = ti;
      for (auto& c : s.counts) c = static_cast<std::int16_t>(static_cast<int>(rng() % 65536) - 32768);
      imu.push_back(s);
    }
    const auto path = dir.write("rt.aedat", test::aedat2_file(chip, sensor, events, imu, 97));
    JaerAedatReader reader(path, {.batch_size = 4093});
    EXPECT_EQ(read_all(reader), events) << chip;
    EXPECT_EQ(reader.counts().aps_samples, 200'000 / 97);
    const auto got = reader.imu();
    ASSERT_EQ(got.size(), imu.size());
    for (std::size_t i = 0; i < imu.size(); ++i) {
      EXPECT_EQ(got[i].t, imu[i].t);
      EXPECT_EQ(got[i].ax, accel(imu[i].counts[0]));
      EXPECT_EQ(got[i].az, accel(imu[i].counts[2]));
      EXPECT_EQ(got[i].gy, gyro(imu[i].counts[5]));
    }
  }
}

TEST(JaerAedat2, ScalesImuByTheConfiguredFullScale) {
  test::TempDir dir;
  test::Aedat2Imu s;
  s.t = 5;
  s.counts[0] = 2048;  // accel x: 1 g at +-16 g (2048 counts per g)
  s.counts[4] = 131;   // gyro x: 1 deg/s at +-250 deg/s (131 counts per deg/s)
  const auto path = dir.write("s.aedat", test::aedat2_file(davis240, {240, 180}, {}, {s}));
  const auto imu = JaerAedatReader(path, {.gyro_full_scale_deg_s = 250, .accel_full_scale_g = 16}).imu();
  ASSERT_EQ(imu.size(), 1u);
  EXPECT_DOUBLE_EQ(imu[0].ax, 9.81);
  EXPECT_DOUBLE_EQ(imu[0].gx, std::numbers::pi / 180);
  EXPECT_THROW(JaerAedatReader(path, {.gyro_full_scale_deg_s = 300}), ConfigError);
  EXPECT_THROW(JaerAedatReader(path, {.accel_full_scale_g = 3}), ConfigError);
}

TEST(JaerAedat2, SkipsAndCountsBrokenImuRuns) {
  test::TempDir dir;
  using test::davis_imu_address;
  const std::string body = bytes_of({
      {davis_imu_address(0, 1), 10},  // two words, then a DVS event
      {davis_imu_address(1, 2), 10},
      {0x0500A800u, 11},
      {davis_imu_address(3, 5), 12},  // a run starting at type 3
      {davis_imu_address(0, 1), 13},  // type 1 missing
      {davis_imu_address(2, 1), 13},
  });
  const auto path = dir.write("b.aedat", test::aedat2_header(davis240) + body);
  JaerAedatReader reader(path);
  EXPECT_EQ(read_all(reader).size(), 1u);
  EXPECT_EQ(reader.counts().imu_samples, 0);
  EXPECT_EQ(reader.counts().imu_incomplete, 5);
  EXPECT_TRUE(reader.imu().empty());
}

TEST(JaerAedat2, ClampsJitterAndRefusesOrStitchesAStepBack) {
  test::TempDir dir;
  const std::string body = bytes_of({
      {0x0500A800u, 5000},
      {0x0500A800u, 4500},  // 500 us back: clamped
      {0x0500A800u, 5100},
      {0x0500A800u, 10},  // a reset: back by 5090 us, at byte h + 24
      {0x0500A800u, 30},
  });
  const std::string header = test::aedat2_header(davis240);
  const auto path = dir.write("j.aedat", header + body);
  try {
    JaerAedatReader reader(path);
    read_all(reader);
    FAIL() << "a step back beyond the tolerance read";
  } catch (const InputError& e) {
    EXPECT_EQ(e.position(), static_cast<std::int64_t>(header.size() + 24));
    EXPECT_NE(std::string(e.what()).find("goes back 5090 us"), std::string::npos) << e.what();
  }
  JaerAedatReader stitched(path, {.stitch_timestamp_resets = true});
  const EventBuffer events = read_all(stitched);
  ASSERT_EQ(events.size(), 5u);
  EXPECT_EQ(events[1].t, 5000);  // clamped
  EXPECT_EQ(events[3].t, 5100);  // continued from the newest time
  EXPECT_EQ(events[4].t, 5120);
  EXPECT_EQ(stitched.counts().reordered, 1);
  EXPECT_EQ(stitched.counts().timestamp_resets, 1);
}

TEST(JaerAedat2, RefusesAnEventOutsideTheSensor) {
  test::TempDir dir;
  const std::string header = test::aedat2_header(davis240);
  // raw x 240 << 12 = 0x000F0000: one column beyond a DAVIS240.
  const auto path = dir.write("o.aedat", header + bytes_of({{0x0500A800u, 1}, {0x000F0000u, 2}}));
  JaerAedatReader reader(path);
  EventBuffer batch;
  try {
    reader.read(batch);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.position(), static_cast<std::int64_t>(header.size() + 8));
    EXPECT_NE(std::string(e.what()).find("outside the 240x180 sensor"), std::string::npos) << e.what();
  }
  // The same word is inside a DAVIS346.
  JaerAedatReader wider(path, {.chip = JaerChip::davis346});
  EXPECT_EQ(read_all(wider).size(), 2u);
}

TEST(JaerAedat2, RefusesAnUnknownOrMissingChipUnlessOverridden) {
  test::TempDir dir;
  const std::string body = bytes_of({{0x0500A800u, 1}});
  const std::string dvs128 = test::aedat2_header("ch.unizh.ini.jaer.chip.retina.DVS128");
  const auto unknown = dir.write("u.aedat", dvs128 + body);
  try {
    JaerAedatReader r(unknown);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.position(), static_cast<std::int64_t>(dvs128.find("# AEChip")));
    EXPECT_NE(std::string(e.what()).find("ch.unizh.ini.jaer.chip.retina.DVS128"), std::string::npos);
  }
  const auto none = dir.write("n.aedat", test::aedat2_header("") + body);
  EXPECT_THROW(JaerAedatReader{none}, InputError);
  JaerAedatReader forced(none, {.chip = JaerChip::davis240});
  EXPECT_EQ(read_all(forced), (EventBuffer{{1, 229, 159, 1}}));
  JaerAedatReader sized(unknown, {.chip = JaerChip::davis240, .resolution = {300, 200}});
  EXPECT_EQ(sized.resolution(), cv::Size(300, 200));
  EXPECT_EQ(read_all(sized), (EventBuffer{{1, 289, 179, 1}}));
}

TEST(JaerAedat2, RefusesBadHeaders) {
  test::TempDir dir;
  for (const std::string& text :
       {std::string(""), std::string("hello"), std::string("#!AER-DAT4.0\r\n"), std::string("#!AER-DAT1.0\r\n"),
        std::string("#!AER-DAT2.0\r\n# AEChip: x"), std::string("# just a comment\r\n")}) {
    const auto path = dir.write("h.aedat", text);
    EXPECT_THROW(JaerAedatReader{path}, InputError) << text;
  }
  const auto long_line = dir.write("l.aedat", "#!AER-DAT2.0\r\n#" + std::string(2u << 20, 'a') + "\r\n");
  EXPECT_THROW(JaerAedatReader{long_line}, InputError);
  EXPECT_THROW(JaerAedatReader{dir / "missing.aedat"}, InputError);
  EXPECT_THROW(JaerAedatReader{dir.path()}, InputError);
}

TEST(JaerAedat, TellsItsVersionsFromTheFirstBytes) {
  EXPECT_EQ(jaer_aedat_version(prefix("#!AER-DAT2.0\r\n# AEChip")), JaerAedatVersion::v2_0);
  EXPECT_EQ(jaer_aedat_version(prefix("#!AER-DAT3.1\r\n#Format")), JaerAedatVersion::v3_1);
  EXPECT_EQ(jaer_aedat_version(prefix("#!AER-DAT3.1\n")), JaerAedatVersion::v3_1);
  EXPECT_FALSE(is_jaer_aedat(prefix("#!AER-DAT4.0\r\n")));
  EXPECT_FALSE(is_jaer_aedat(prefix("#!AER-DAT3.0\r\n")));
  EXPECT_FALSE(is_jaer_aedat(prefix("#!AER-DAT2.01\r\n")));
  EXPECT_FALSE(is_jaer_aedat(prefix("#!AER-DAT2")));
  EXPECT_FALSE(is_jaer_aedat(prefix("t,x,y,p\n")));
  EXPECT_FALSE(is_jaer_aedat({}));
  EXPECT_EQ(to_string(JaerAedatVersion::v2_0), "2.0");
  EXPECT_EQ(to_string(JaerAedatVersion::v3_1), "3.1");
}

// Cut at every byte: a cut inside the header or a record is an InputError (or, salvaging, the
// events before it); a cut between records reads the events before it. Never a crash.
TEST(JaerAedat2, SurvivesTruncationAtEveryByte) {
  test::TempDir dir;
  EventBuffer events = {{10, 1, 2, 1}, {20, 3, 4, 0}, {30, 239, 179, 1}};
  test::Aedat2Imu s;
  s.t = 25;
  s.counts[0] = 100;
  const std::string full = test::aedat2_file(davis240, {240, 180}, events, {s}, 2);
  const std::size_t header = test::aedat2_header(davis240).size();
  for (std::size_t cut = 0; cut < full.size(); ++cut) {
    const auto path = dir.write("t.aedat", full.substr(0, cut));
    for (const bool salvage : {false, true}) {
      try {
        JaerAedatReader reader(path, {.salvage = salvage});
        const EventBuffer got = read_all(reader);
        (void)reader.imu();
        ASSERT_GE(cut, header) << cut;
        ASSERT_TRUE(salvage || (cut - header) % 8 == 0) << cut;
        ASSERT_LE(got.size(), events.size());
        EXPECT_TRUE(std::equal(got.begin(), got.end(), events.begin())) << cut;
        EXPECT_EQ(reader.salvage_summary().empty(), (cut - header) % 8 == 0) << cut;
      } catch (const InputError& e) {
        EXPECT_TRUE(cut < header || (!salvage && (cut - header) % 8 != 0)) << cut << ": " << e.what();
      }
    }
  }
}

}  // namespace
}  // namespace evalt
