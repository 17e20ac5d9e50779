// PropheseeRawReader: hand-built EVT 2.0 and 2.1 frames, header styles and refusals, round
// trips of all three encodings through the test writers, and truncation at every byte.
#include "evalt/io/events/prophesee_raw.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "evalt/core/error.hpp"
#include "io/events/prophesee_test_writer.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

namespace tp = test::prophesee;

std::string words32(std::initializer_list<std::uint32_t> ws) {
  std::string s;
  for (const std::uint32_t w : ws) tp::put32(s, w);
  return s;
}

EventBuffer read_file(const std::filesystem::path& p, PropheseeRawReader::Config config = {}) {
  PropheseeRawReader reader(p, config);
  return read_all(reader);
}

// EVT 2.0, every word type, and a wrap of the 34-bit time.
const std::string evt2_frame = words32({
    0x80000001,  // EVT_TIME_HIGH 1: time base 1 << 6 = 64 us
    0x114A00F0,  // CD_ON, time low 5, x = 320, y = 240: (320, 240) ON at 69 us
    0x0FD3F9DF,  // CD_OFF, time low 63, x = 639, y = 479: (639, 479) OFF at 127 us
    0xA0000101,  // EXT_TRIGGER channel 1, value 1: counted
    0xE0000000,  // OTHERS: skipped
    0xF0000000,  // CONTINUED: skipped
    0x8FFFFFFF,  // EVT_TIME_HIGH 0xFFFFFFF: time base 17179869120 us
    0x10000802,  // CD_ON, time low 0, x = 1, y = 2
    0x80000000,  // EVT_TIME_HIGH 0: the wrap, time base 2^34 = 17179869184 us
    0x00C00000,  // CD_OFF, time low 3, x = 0, y = 0
});
const EventBuffer evt2_events = {{69, 320, 240, 1}, {127, 639, 479, 0}, {17179869120, 1, 2, 1}, {17179869187, 0, 0, 0}};

TEST(PropheseeRaw, DecodesEvt2Exactly) {
  test::TempDir dir;
  const auto p = dir.write("a.raw", tp::raw_header("2.0", "", 640, 480) + evt2_frame);
  PropheseeRawReader reader(p);
  EXPECT_EQ(reader.encoding(), PropheseeEncoding::evt2);
  EXPECT_EQ(reader.encoding_name(), "EVT 2.0");
  EXPECT_EQ(reader.resolution(), cv::Size(640, 480));
  EXPECT_EQ(read_all(reader), evt2_events);
  EXPECT_EQ(reader.counts().triggers, 1);
  EXPECT_EQ(reader.counts().skipped_words, 2);
  EXPECT_EQ(reader.counts().time_wraps, 1);
  const PropheseeSummary s = reader.summary();
  EXPECT_EQ(s.counts.events, 4);
  EXPECT_EQ(s.counts.t_first, 69);
  EXPECT_EQ(s.counts.t_last, 17179869187);
  EXPECT_EQ(s.encoding, "EVT 2.0");
  ASSERT_FALSE(reader.header().empty());
  EXPECT_EQ(reader.header()[0], (std::pair<std::string, std::string>("camera_integrator_name", "Prophesee")));
}

// EVT 2.1: 32-pixel masks.
const std::vector<std::uint64_t> evt21_words = {
    0x8000000200000000,  // EVT_TIME_HIGH 2: time base 128 us
    0x1282000780000001,  // EVT_POS, time low 10, x = 64, y = 7, mask bits 0 and 31: x = 64, 95
    0x02D301DFC0000000,  // EVT_NEG, time low 11, x = 608, y = 479, mask bits 30, 31: x = 638, 639
    0xA000000100000000,  // EXT_TRIGGER value 1: counted
    0x1000000000000000,  // EVT_POS with an empty mask: nothing
    0xE000000000000000,  // OTHERS: skipped
};
const EventBuffer evt21_events = {{138, 64, 7, 1}, {138, 95, 7, 1}, {139, 638, 479, 0}, {139, 639, 479, 0}};

TEST(PropheseeRaw, DecodesEvt21ExactlyInBothWordOrders) {
  test::TempDir dir;
  std::string body;
  for (const std::uint64_t w : evt21_words) tp::put64(body, w);
  EXPECT_EQ(read_file(dir.write("a.raw", tp::raw_header("", "EVT21", 640, 480) + body)), evt21_events);
  std::string legacy;
  for (const std::uint64_t w : evt21_words) tp::put64(legacy, w, true);
  const auto p = dir.write("b.raw", tp::raw_header("2.1", "EVT21", 640, 480, false, ";endianness=legacy") + legacy);
  PropheseeRawReader reader(p);
  EXPECT_EQ(read_all(reader), evt21_events);
  EXPECT_EQ(reader.counts().triggers, 1);
  EXPECT_EQ(reader.counts().skipped_words, 1);
}

TEST(PropheseeRaw, ReadsBothHeaderStylesAndTheResolutionOverride) {
  test::TempDir dir;
  const std::string body = tp::encode_evt3(EventBuffer{{5, 1, 2, 1}});
  EXPECT_EQ(PropheseeRawReader(dir.write("old.raw", tp::raw_header("3.0", "", 346, 260) + body)).resolution(),
            cv::Size(346, 260));
  EXPECT_EQ(PropheseeRawReader(dir.write("new.raw", tp::raw_header("", "EVT3", 1280, 720, false) + body)).resolution(),
            cv::Size(1280, 720));
  // No "% end": data starts at the first line that is not "% ".
  const auto no_end = dir.write("noend.raw", "% evt 3.0\n% geometry 640x480\n" + body);
  PropheseeRawReader r(no_end);
  EXPECT_EQ(r.data_offset(), 29);
  EXPECT_EQ(read_all(r), (EventBuffer{{5, 1, 2, 1}}));
  // No geometry at all: an error, unless the config gives one.
  const auto bare = dir.write("bare.raw", tp::raw_header("3.0", "", 640, 480, false) + body);
  EXPECT_THROW(PropheseeRawReader{bare}, InputError);
  EXPECT_EQ(read_file(bare, {.resolution = {32, 32}}), (EventBuffer{{5, 1, 2, 1}}));
  EXPECT_THROW(PropheseeRawReader(bare, {.resolution = {0, 5}}), ConfigError);
}

void expect_open_error(const std::string& contents, std::int64_t offset, const std::string& part) {
  test::TempDir dir;
  try {
    PropheseeRawReader reader(dir.write("x.raw", contents));
    EventBuffer batch;
    while (reader.read(batch)) {}
    FAIL() << "no error, expected " << part;
  } catch (const InputError& e) {
    EXPECT_EQ(e.position(), offset) << e.what();
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(PropheseeRaw, RefusesBadHeadersByName) {
  expect_open_error("% evt 4.0\n% geometry 640x480\n% end\n", 0, "'evt 4.0' is not read");
  expect_open_error("% format HISTO3D;height=480;width=640\n% end\n", 0, "'HISTO3D' is not read");
  expect_open_error("% date x\n% geometry 640x480\n% end\n", 0, "names no encoding");
  expect_open_error("% evt 3.0\n% geometry 640x48z\n% end\n", 10, "bad sensor size");
  const std::string two_sizes = "% evt 3.0\n% format EVT3;height=480;width=640\n% geometry 320x240\n% end\n";
  expect_open_error(two_sizes, static_cast<std::int64_t>(two_sizes.find("% geometry")),
                    "two sensor sizes, 640x480 and 320x240");
  expect_open_error("% evt 2.0\n% format EVT3;height=480;width=640\n% end\n", 10, "two encodings");
  expect_open_error("% evt 3.0\n% format EVT3;height=480;width=640;endianness=big\n% end\n", 10, "endianness 'big'");
  expect_open_error("% evt 3.0\n% geometry 640x480\n% end", 29, "ends inside a header line");
  expect_open_error("\x01\x02", 0, "no RAW header");
}

TEST(PropheseeRaw, EventOutsideTheGeometryIsAnErrorAtItsWord) {
  const std::string header = tp::raw_header("2.0", "", 320, 240);
  // CD_ON (320, 240) is outside 320x240: the second word.
  expect_open_error(header + evt2_frame, static_cast<std::int64_t>(header.size()) + 4, "(320, 240) outside");
}

TEST(PropheseeRaw, TimeGoingBackIsAnError) {
  const std::string header = tp::raw_header("2.0", "", 640, 480);
  // Time base 64 * 100, an event, then the time-high falls by 20 (1280 us back).
  expect_open_error(header + words32({0x80000064, 0x10000000, 0x80000050, 0x10000000}),
                    static_cast<std::int64_t>(header.size()) + 12, "goes back 1280 us");
}

// A round trip keeps every event: random events on 640x480 over 40 s (two EVT 3.0 wraps).
class RoundTrip : public ::testing::TestWithParam<int> {};

TEST_P(RoundTrip, KeepsEveryEvent) {
  const EventBuffer events = tp::random_events(60'000, 640, 480, 1'000'000, 7000, 7);
  ASSERT_GT(events.back().t, 2 * (1 << 24));
  std::string file;
  switch (GetParam()) {
    case 0:
      file = tp::raw_header("2.0", "EVT2", 640, 480) + tp::encode_evt2(events, 97);
      break;
    case 1:
      file = tp::raw_header("2.1", "EVT21", 640, 480) + tp::encode_evt21(events, false, 97);
      break;
    case 2:
      file = tp::raw_header("2.1", "EVT21", 640, 480, true, ";endianness=legacy") + tp::encode_evt21(events, true, 97);
      break;
    default:
      file = tp::raw_header("3.0", "EVT3", 640, 480) + tp::encode_evt3(events, 97);
      break;
  }
  test::TempDir dir;
  const auto p = dir.write("r.raw", file);
  for (const std::size_t batch_size : {std::size_t{1} << 16, std::size_t{1000}, std::size_t{1}}) {
    PropheseeRawReader reader(p, {.batch_size = batch_size});
    EventBuffer all, batch;
    while (reader.read(batch)) {
      ASSERT_FALSE(batch.empty());
      ASSERT_LE(batch.size(), std::max<std::size_t>(batch_size, 32));
      all.insert(all.end(), batch.begin(), batch.end());
    }
    ASSERT_EQ(all.size(), events.size());
    EXPECT_EQ(all, events);
    EXPECT_GT(reader.counts().triggers, 0);
    EXPECT_EQ(reader.counts().reordered, 0);
    if (GetParam() == 3) {
      EXPECT_EQ(reader.counts().time_wraps, 2);
    }
    if (batch_size == 1000) break;  // one batch size of 1 is slow enough
  }
}

INSTANTIATE_TEST_SUITE_P(Encodings, RoundTrip, ::testing::Values(0, 1, 2, 3));

// Truncation at every byte: the header cut is an error; a cut in the words is an error, or
// with salvage the events of the whole words before the cut.
TEST(PropheseeRaw, TruncationAtEveryByte) {
  const EventBuffer events = tp::random_events(40, 640, 480, 5000, 50, 3);
  test::TempDir dir;
  struct Case {
    std::string header, body;
    int word;
  };
  const std::vector<Case> cases = {
      {tp::raw_header("2.0", "", 640, 480), tp::encode_evt2(events, 7), 4},
      {tp::raw_header("2.1", "", 640, 480), tp::encode_evt21(events, false, 7), 8},
      {tp::raw_header("3.0", "", 640, 480), tp::encode_evt3(events, 7), 2},
  };
  for (const Case& c : cases) {
    const std::string file = c.header + c.body;
    // The events of the first k whole words, found by reading the cut files at word ends.
    for (std::size_t cut = 0; cut < file.size(); ++cut) {
      const auto p = dir.write("cut.raw", file.substr(0, cut));
      for (const bool salvage : {false, true}) {
        try {
          const EventBuffer got = read_file(p, {.salvage = salvage});
          if (cut <= c.header.size()) {  // a header cut after a whole line: no words
            ASSERT_TRUE(got.empty()) << cut;
            continue;
          }
          // Read: the words were whole, or salvaged.
          const std::size_t data = cut - c.header.size(), word = static_cast<std::size_t>(c.word);
          ASSERT_TRUE(salvage || data % word == 0) << cut;
          const std::string whole = file.substr(0, c.header.size() + data / word * word);
          ASSERT_EQ(got, read_file(dir.write("whole.raw", whole))) << cut;
          ASSERT_LE(got.size(), events.size());
          ASSERT_TRUE(std::equal(got.begin(), got.end(), events.begin())) << cut;
        } catch (const InputError& e) {
          if (cut >= c.header.size()) {
            ASSERT_FALSE(salvage) << cut << ": " << e.what();
            ASSERT_NE((cut - c.header.size()) % static_cast<std::size_t>(c.word), 0u) << cut << ": " << e.what();
            ASSERT_NE(std::string(e.what()).find("truncated file"), std::string::npos) << e.what();
          }
        }
      }
    }
    // The whole file reads whole; salvage says nothing.
    PropheseeRawReader reader(dir.write("all.raw", file), {.salvage = true});
    EXPECT_EQ(read_all(reader), events);
    EXPECT_EQ(reader.salvage_summary(), "");
  }
  const auto p = dir.write("odd.raw", cases[2].header + cases[2].body + "x");
  PropheseeRawReader reader(p, {.salvage = true});
  EXPECT_EQ(read_all(reader), events);
  EXPECT_NE(reader.salvage_summary().find("truncated file: the last word has 1 of its 2 bytes"), std::string::npos);
}

TEST(PropheseeRaw, DetectsTheFormatFromTheFirstBytes) {
  const auto bytes = [](const std::string& s) { return std::vector<std::uint8_t>(s.begin(), s.end()); };
  EXPECT_TRUE(is_prophesee_raw(bytes(tp::raw_header("3.0", "", 640, 480))));
  EXPECT_TRUE(is_prophesee_raw(bytes("% format EVT21;height=1;width=1\n")));
  EXPECT_TRUE(is_prophesee_raw(bytes("% evt 2.0\n% geometry 640x4")));  // cut after the evt line
  EXPECT_FALSE(is_prophesee_raw(bytes(tp::dat_header(640, 480))));
  EXPECT_FALSE(is_prophesee_raw(bytes("#!AER-DAT4.0\r\n")));
  EXPECT_FALSE(is_prophesee_raw(bytes("")));
  EXPECT_FALSE(is_prophesee_raw(bytes("% ev")));
}

}  // namespace
}  // namespace evalt
