#include "evalt/io/events/csv_event_reader.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>

#include "evalt/core/error.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

using Layout = CsvEventReader::Layout;

EventBuffer read_all(CsvEventReader& reader) {
  EventBuffer all, batch;
  while (reader.read(batch)) all.insert(all.end(), batch.begin(), batch.end());
  return all;
}

EventBuffer read_text(const std::string& text, CsvEventReader::Config config = {}) {
  auto reader = CsvEventReader::from_text("mem.csv", text, config);
  return read_all(reader);
}

/// The message of the InputError that reading `text` throws, or "" if none.
std::string error_of(const std::string& text, CsvEventReader::Config config = {}) {
  try {
    read_text(text, config);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CsvEventReader, ParsesHeaderCsvExactly) {
  auto reader = CsvEventReader::from_text("mem.csv", "t,x,y,p\n10,1,2,1\n20,639,479,0\n30,0,0,-1\n");
  EXPECT_EQ(reader.layout(), Layout::csv_microseconds);
  const EventBuffer events = read_all(reader);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0], (Event{.t = 10, .x = 1, .y = 2, .polarity = 1}));
  EXPECT_EQ(events[1], (Event{.t = 20, .x = 639, .y = 479, .polarity = 0}));
  EXPECT_EQ(events[2], (Event{.t = 30, .x = 0, .y = 0, .polarity = 0}));
  EXPECT_EQ(reader.events_read(), 3);
}

TEST(CsvEventReader, AcceptsCommentsBlankLinesCrlfExtraColumnsAndLongNames) {
  const auto events =
      read_text("# recorded by hand\r\ntimestamp,x,y,polarity,extra\r\n\r\n5,3,4,1,foo\r\n# note\r\n6, 7 ,8,0,bar");
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0], (Event{.t = 5, .x = 3, .y = 4, .polarity = 1}));
  EXPECT_EQ(events[1], (Event{.t = 6, .x = 7, .y = 8, .polarity = 0}));
}

TEST(CsvEventReader, ParsesTxtSecondsExactlyToTheMicrosecond) {
  auto reader = CsvEventReader::from_text(
      "mem.txt", "1633953690.975950 12 34 1\n1633953690.9759504 1 2 0\n1633953691\t3\t4\t-1\n");
  EXPECT_EQ(reader.layout(), Layout::txt_seconds);
  const auto events = read_all(reader);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].t, 1633953690975950);
  EXPECT_EQ(events[0].x, 12);
  EXPECT_EQ(events[0].y, 34);
  EXPECT_EQ(events[0].polarity, 1);
  EXPECT_EQ(events[1].t, 1633953690975950);  // 0.4 us rounds down
  EXPECT_EQ(events[2], (Event{.t = 1633953691000000, .x = 3, .y = 4, .polarity = 0}));
}

TEST(CsvEventReader, TxtRoundsBeyondSixDecimalsAndTakesExponents) {
  const auto events = read_text("0.0000015 0 0 1\n2e-3 0 0 1\n");
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].t, 2);
  EXPECT_EQ(events[1].t, 2000);
}

TEST(CsvEventReader, BatchesHaveTheConfiguredSizeAndConcatenateToTheWhole) {
  std::string text = "t,x,y,p\n";
  for (int i = 0; i < 1000; ++i) text += std::to_string(i * 3) + "," + std::to_string(i % 640) + ",1,1\n";
  CsvEventReader::Config small;
  small.batch_size = 7;
  auto reader = CsvEventReader::from_text("mem.csv", text, small);
  EventBuffer batch, all;
  std::size_t batches = 0;
  while (reader.read(batch)) {
    EXPECT_LE(batch.size(), 7u);
    ++batches;
    all.insert(all.end(), batch.begin(), batch.end());
  }
  EXPECT_EQ(batches, (1000 + 6) / 7);
  EXPECT_EQ(all, read_text(text));
  ASSERT_EQ(all.size(), 1000u);
  EXPECT_EQ(all[999].t, 2997);
}

TEST(CsvEventReader, StreamsFilesLargerThanItsChunk) {
  // More than the 1 MiB chunk, so lines straddle chunk boundaries.
  test::TempDir dir;
  std::string text = "t,x,y,p\n";
  const int n = 120000;
  for (int i = 0; i < n; ++i)
    text += std::to_string(1000000 + i) + "," + std::to_string(i % 640) + "," + std::to_string(i % 480) + "," +
            std::to_string(i % 2) + "\n";
  ASSERT_GT(text.size(), std::size_t{1} << 20);
  CsvEventReader reader(dir.write("big.csv", text));
  const auto events = read_all(reader);
  ASSERT_EQ(events.size(), static_cast<std::size_t>(n));
  for (int i = 0; i < n; i += 997) {
    ASSERT_EQ(events[static_cast<std::size_t>(i)], (Event{.t = 1000000 + i,
                                                          .x = static_cast<std::uint16_t>(i % 640),
                                                          .y = static_cast<std::uint16_t>(i % 480),
                                                          .polarity = static_cast<std::uint8_t>(i % 2)}))
        << i;
  }
}

TEST(CsvEventReader, EmptyAndCommentOnlyFilesHoldNoEvents) {
  EXPECT_TRUE(read_text("").empty());
  EXPECT_TRUE(read_text("# nothing\n\n").empty());
  EXPECT_TRUE(read_text("t,x,y,p\n").empty());
}

TEST(CsvEventReader, ClampsSmallReorderingAndCountsIt) {
  auto reader = CsvEventReader::from_text("mem.csv", "t,x,y,p\n100,0,0,1\n90,1,1,1\n120,2,2,1\n");
  const auto events = read_all(reader);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[1].t, 100);
  EXPECT_EQ(reader.events_reordered(), 1);
}

struct BadCase {
  const char* name;
  std::string text;
  std::string expected;  // substring of the message, which must also name the line
};

TEST(CsvEventReader, EveryBadInputNamesFileLineAndProblem) {
  CsvEventReader::Config vga;
  vga.resolution = {640, 480};
  const BadCase cases[] = {
      {"non-numeric t", "t,x,y,p\n1,2,3,1\nabc,2,3,1\n", "mem.csv:3: bad timestamp"},
      {"non-numeric x", "t,x,y,p\n1,a,3,1\n", "mem.csv:2: bad x"},
      {"fractional x", "t,x,y,p\n1,2.5,3,1\n", "mem.csv:2: bad x"},
      {"missing column", "t,x,y,p\n1,2,3\n", "mem.csv:2: missing column 'p'"},
      {"missing two columns", "t,x,y,p\n1,2\n", "mem.csv:2: missing column 'y'"},
      {"x outside resolution", "t,x,y,p\n1,640,3,1\n", "mem.csv:2: pixel (640, 3) is outside the declared 640x480"},
      {"y outside resolution", "t,x,y,p\n1,0,480,1\n", "mem.csv:2: pixel (0, 480) is outside"},
      {"negative x", "t,x,y,p\n1,-1,3,1\n", "mem.csv:2: pixel (-1, 3) is out of range"},
      {"bad polarity", "t,x,y,p\n1,2,3,2\n", "mem.csv:2: bad polarity 2"},
      {"time going back", "t,x,y,p\n5000,1,1,1\n3000,1,1,1\n", "mem.csv:3: timestamp 3000 us goes back 2000 us"},
      {"negative time", "t,x,y,p\n-5,1,1,1\n", "mem.csv:2: negative timestamp"},
      // 20 digits: beyond int64 (and, under UBSan, no signed overflow on the way there).
      {"time beyond int64", "t,x,y,p\n99999999999999999999,1,1,1\n", "mem.csv:2: bad timestamp"},
      {"x with 20 digits", "t,x,y,p\n1,99999999999999999999,1,1\n", "mem.csv:2: bad x"},
      {"trailing text", "t,x,y,p\n1,2,3,1 x\n", "mem.csv:2: unexpected text after the polarity"},
      {"wrong header", "time,x,y,p\n1,2,3,1\n", "mem.csv:1: bad header"},
      {"missing header", "1,2,3,1\n", "mem.csv:1: missing header"},
      {"txt missing column", "0.1 2 3\n", "mem.csv:1: missing column 'p'"},
      {"txt bad seconds", "0.1 2 3 1\nx.2 2 3 1\n", "mem.csv:2: bad timestamp"},
      {"binary garbage", std::string("t,x,y,p\n1,2,3,1\n\x01\x02\xff\0zz\n", 23), "mem.csv:3: bad timestamp"},
  };
  for (const auto& c : cases) {
    const std::string message = error_of(c.text, vga);
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.name << ": got '" << message << "'";
  }
}

TEST(CsvEventReader, BoundaryPixelsOfTheDeclaredResolution) {
  CsvEventReader::Config c;
  c.resolution = {640, 480};
  EXPECT_EQ(read_text("t,x,y,p\n1,639,479,1\n", c).size(), 1u);
  EXPECT_FALSE(error_of("t,x,y,p\n1,640,479,1\n", c).empty());
  EXPECT_FALSE(error_of("t,x,y,p\n1,639,480,1\n", c).empty());
  EXPECT_FALSE(error_of("t,x,y,p\n1,65536,0,1\n").empty());  // does not fit 16 bits
}

TEST(CsvEventReader, ToleranceIsConfigurable) {
  CsvEventReader::Config strict;
  strict.reorder_tolerance_us = 0;
  EXPECT_FALSE(error_of("t,x,y,p\n100,0,0,1\n99,0,0,1\n", strict).empty());
  EXPECT_TRUE(error_of("t,x,y,p\n100,0,0,1\n100,0,0,1\n", strict).empty());
}

TEST(CsvEventReader, MissingFileAndDirectoryAreInputErrors) {
  test::TempDir dir;
  EXPECT_THROW(CsvEventReader(dir / "absent.csv"), InputError);
  EXPECT_THROW(CsvEventReader(dir.path()), InputError);
}

TEST(CsvEventReader, RejectsBadConfig) {
  CsvEventReader::Config c;
  c.batch_size = 0;
  EXPECT_THROW(CsvEventReader::from_text("m", "", c), ConfigError);
  c = {};
  c.reorder_tolerance_us = -1;
  EXPECT_THROW(CsvEventReader::from_text("m", "", c), ConfigError);
}

TEST(CsvEventReader, MutatedInputNeverCrashes) {
  // Property: any byte-level damage gives events or an InputError, nothing else.
  const std::string good = "t,x,y,p\n10,1,2,1\n20,3,4,0\n30,5,6,1\n40,7,8,0\n";
  std::mt19937 rng(42);
  CsvEventReader::Config c;
  c.resolution = {16, 16};
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text = good;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < edits; ++k) {
      const std::size_t pos = rng() % text.size();
      switch (rng() % 3) {
        case 0:
          text[pos] = static_cast<char>(rng() % 256);
          break;
        case 1:
          text.erase(pos, 1 + rng() % 5);
          break;
        default:
          text.insert(pos, 1, ",\n-.e 9"[rng() % 7]);
          break;
      }
      if (text.empty()) text = "x";
    }
    try {
      for (const Event& e : read_text(text, c)) {
        ASSERT_LT(e.x, 16);
        ASSERT_LT(e.y, 16);
      }
    } catch (const InputError&) {}
  }
}

}  // namespace
}  // namespace evalt
