#include "evalt/io/events/csv_event_writer.hpp"

#include <gtest/gtest.h>

#include <random>

#include "evalt/io/events/csv_event_reader.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

TEST(CsvEventWriter, WritesTheContractLayoutExactly) {
  test::TempDir dir;
  const auto path = dir / "events.csv";
  CsvEventWriter writer(path);
  const Event events[] = {{.t = 1633953690975950, .x = 345, .y = 259, .polarity = 1}, {.t = 7, .x = 0, .y = 0}};
  writer.write(events);
  EXPECT_FALSE(std::filesystem::exists(path));
  writer.close();
  EXPECT_EQ(test::read_text(path), "t,x,y,p\n1633953690975950,345,259,1\n7,0,0,0\n");
}

TEST(CsvEventWriter, WritesTxtInExactSeconds) {
  test::TempDir dir;
  const auto path = dir / "events.txt";
  CsvEventWriter writer(path, EventTextLayout::txt_seconds);
  const Event events[] = {{.t = 7, .x = 0, .y = 0},
                          {.t = 2'000'000, .x = 1, .y = 2, .polarity = 1},
                          {.t = 1633953690975950, .x = 345, .y = 259, .polarity = 1}};
  writer.write(events);
  writer.close();
  EXPECT_EQ(test::read_text(path), "0.000007 0 0 0\n2.000000 1 2 1\n1633953690.975950 345 259 1\n");
  // ...which the reader takes back to the microsecond.
  CsvEventReader reader(path);
  EventBuffer back, batch;
  while (reader.read(batch)) back.insert(back.end(), batch.begin(), batch.end());
  ASSERT_EQ(back.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(back[i], events[i]);
}

TEST(CsvEventWriter, RoundTripsThroughTheReader) {
  test::TempDir dir;
  std::mt19937 rng(3);
  EventBuffer events(250000);
  std::int64_t t = 1'000'000;
  for (auto& e : events) {
    t += rng() % 3;
    e = {.t = t,
         .x = static_cast<std::uint16_t>(rng() % 640),
         .y = static_cast<std::uint16_t>(rng() % 480),
         .polarity = static_cast<std::uint8_t>(rng() % 2)};
  }
  CsvEventWriter writer(dir / "e.csv");
  // Odd batch sizes on purpose.
  for (std::size_t i = 0; i < events.size(); i += 7777) {
    writer.write(EventView(events).subspan(i, std::min<std::size_t>(7777, events.size() - i)));
  }
  writer.close();
  CsvEventReader reader(dir / "e.csv");
  EventBuffer all, batch;
  while (reader.read(batch)) all.insert(all.end(), batch.begin(), batch.end());
  EXPECT_EQ(all, events);
}

TEST(CsvEventWriter, AbandonedWriterLeavesNoFile) {
  test::TempDir dir;
  {
    CsvEventWriter writer(dir / "e.csv");
    const Event e{.t = 1};
    writer.write(std::span(&e, 1));
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "e.csv"));
}

}  // namespace
}  // namespace evalt
