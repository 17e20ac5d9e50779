// PropheseeDatReader: a hand-built file, header checks and refusals, a round trip, and
// truncation at every byte.
#include "evalt/io/events/prophesee_dat.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "evalt/core/error.hpp"
#include "io/events/prophesee_test_writer.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

namespace tp = test::prophesee;

std::string records(std::initializer_list<std::pair<std::uint32_t, std::uint32_t>> rs) {
  std::string s;
  for (const auto& [t, packed] : rs) {
    tp::put32(s, t);
    tp::put32(s, packed);
  }
  return s;
}

const std::string type_cd = std::string("\x0C\x08", 2);  // EventCD (12), 8 bytes each

TEST(PropheseeDat, DecodesRecordsExactly) {
  test::TempDir dir;
  const std::string body = records({
      {100, 0x1001C005},         // t 100, x = 5, y = 7 (7 << 14), polarity 1 (1 << 28)
      {200, 0x0077C27F},         // t 200, x = 639, y = 479, polarity 0
      {0xFFFFFFF0, 0x00000000},  // t 2^32 - 16, (0, 0) OFF
      {0x00000010, 0x10000001},  // t 16 after the wrap: 2^32 + 16, (1, 0) ON
  });
  const std::string header = tp::dat_header(640, 480);
  PropheseeDatReader reader(dir.write("a.dat", header + type_cd + body));
  EXPECT_EQ(reader.resolution(), cv::Size(640, 480));
  EXPECT_EQ(reader.event_type_name(), "EventCD");
  EXPECT_EQ(reader.data_offset(), static_cast<std::int64_t>(header.size()) + 2);
  EXPECT_EQ(read_all(reader),
            (EventBuffer{{100, 5, 7, 1}, {200, 639, 479, 0}, {4294967280, 0, 0, 0}, {4294967312, 1, 0, 1}}));
  EXPECT_EQ(reader.counts().time_wraps, 1);
  EXPECT_EQ(reader.summary().counts.events, 4);
  EXPECT_EQ(reader.summary().encoding, "DAT (EventCD)");
  EXPECT_EQ(reader.header()[0], (std::pair<std::string, std::string>("Data", "file containing CD events")));
}

void expect_error(const std::string& contents, std::int64_t offset, const std::string& part,
                  PropheseeDatReader::Config config = {}) {
  test::TempDir dir;
  try {
    PropheseeDatReader reader(dir.write("x.dat", contents), config);
    EventBuffer batch;
    while (reader.read(batch)) {}
    FAIL() << "no error, expected " << part;
  } catch (const InputError& e) {
    EXPECT_EQ(e.position(), offset) << e.what();
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(PropheseeDat, RefusesOtherEventTypesAndBadHeaders) {
  const std::string h = tp::dat_header(640, 480);
  const auto at = static_cast<std::int64_t>(h.size());
  expect_error(h + std::string("\x0E\x08", 2), at, "event type EventExtTrigger is not read");
  expect_error(h + std::string("\x07\x08", 2), at, "event type 7 is not read");
  expect_error(h + std::string("\x0C\x10", 2), at + 1, "event size 16");
  expect_error(h + "\x0C", at, "ends before the event type and size");
  expect_error("% Data file containing IMU events\n% Version 2\n\x0C\x08", 0, "holds IMU events");
  expect_error("% Version 2\n% Width 4\n% Height 4\n\x0C\x08", 0, "not a DAT file");
  expect_error("% Data file containing CD events\n% Version 1\n% Width 4\n% Height 4\n\x0C\x08", 33,
               "version 1 is not read");
  expect_error("% Data file containing CD events\n% Version 2\n\x0C\x08", 0, "no sensor size");
  expect_error("% Data file containing CD events\n% Version 2\n% Width 4\n\x0C\x08", 45, "only one of Width");
  expect_error("% Data file containing CD events\n% Version 2\n% Width 0\n% Height 4\n\x0C\x08", 45, "bad Width");
  // Outside the sensor, a bad polarity, time going back: at the record.
  expect_error(h + type_cd + records({{1, 0}, {2, 640}}), at + 10, "(640, 0) outside the 640x480");
  expect_error(h + type_cd + records({{1, 0x20000000}}), at + 2, "polarity 2");
  expect_error(h + type_cd + records({{5000, 0}, {3000, 0}}), at + 10, "goes back 2000 us");
  // Without Width and Height, the config's resolution makes the file readable.
  test::TempDir dir;
  const auto p = dir.write("r.dat", "% Data file containing Event2D events\n% Version 2\n" + std::string("\0\x08", 2) +
                                        records({{9, 3 | (2 << 14)}}));
  PropheseeDatReader reader(p, {.resolution = {4, 4}});
  EXPECT_EQ(reader.event_type_name(), "Event2d");
  EXPECT_EQ(read_all(reader), (EventBuffer{{9, 3, 2, 0}}));
}

TEST(PropheseeDat, RoundTripKeepsEveryEvent) {
  const EventBuffer events = tp::random_events(50'000, 640, 480, 0, 200, 11);
  test::TempDir dir;
  const auto p = dir.write("r.dat", tp::encode_dat(events, 640, 480));
  for (const std::size_t batch_size : {std::size_t{1} << 16, std::size_t{777}}) {
    PropheseeDatReader reader(p, {.batch_size = batch_size});
    EventBuffer all, batch;
    while (reader.read(batch)) {
      ASSERT_LE(batch.size(), batch_size);
      all.insert(all.end(), batch.begin(), batch.end());
    }
    EXPECT_EQ(all, events);
  }
}

TEST(PropheseeDat, TruncationAtEveryByte) {
  const EventBuffer events = tp::random_events(30, 640, 480, 0, 100, 5);
  const std::string file = tp::encode_dat(events, 640, 480);
  const std::size_t data = tp::dat_header(640, 480).size() + 2;
  test::TempDir dir;
  for (std::size_t cut = 0; cut < file.size(); ++cut) {
    const auto p = dir.write("cut.dat", file.substr(0, cut));
    for (const bool salvage : {false, true}) {
      try {
        PropheseeDatReader reader(p, {.salvage = salvage});
        const EventBuffer got = read_all(reader);
        ASSERT_GE(cut, data) << cut;
        ASSERT_TRUE(salvage || (cut - data) % 8 == 0) << cut;
        ASSERT_EQ(got, EventBuffer(events.begin(), events.begin() + static_cast<std::ptrdiff_t>((cut - data) / 8)));
        EXPECT_EQ(reader.salvage_summary().empty(), (cut - data) % 8 == 0);
      } catch (const InputError& e) {
        ASSERT_TRUE(cut < data || (!salvage && (cut - data) % 8 != 0)) << cut << ": " << e.what();
      }
    }
  }
}

TEST(PropheseeDat, DetectsTheFormatFromTheFirstBytes) {
  const std::string h = tp::dat_header(640, 480);
  EXPECT_TRUE(is_prophesee_dat(std::vector<std::uint8_t>(h.begin(), h.end())));
  const std::string raw = tp::raw_header("3.0", "", 640, 480);
  EXPECT_FALSE(is_prophesee_dat(std::vector<std::uint8_t>(raw.begin(), raw.end())));
}

}  // namespace
}  // namespace evalt
