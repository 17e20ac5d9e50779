// The readers' io_threads: at 2 and 3 threads, the same batches, the same errors (file, byte
// or line) after the same events, and no hang when a reader is dropped mid-file.

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <string>

#include "evalt/core/error.hpp"
#include "evalt/io/events/aedat4.hpp"
#include "evalt/io/events/csv_event_reader.hpp"
#include "evalt/io/events/csv_event_writer.hpp"
#include "evalt/io/events/event_file.hpp"
#include "fuzz/fuzz_input.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

const std::filesystem::path data_dir(EVALT_DATA_DIR);

// What a reader hands out until it ends or throws, as the fuzz targets compare it.
using fuzz::read_through;
using fuzz::Reading;

Reading read_aedat4(const std::filesystem::path& p, int io_threads, bool salvage = false) {
  Aedat4Reader reader(p, {.salvage = salvage, .io_threads = io_threads});
  Reading r = read_through([&](EventBuffer& b) { return reader.read_events(b); });
  if (salvage) r.error = reader.salvage_summary();
  return r;
}

Reading read_text_file(const std::filesystem::path& p, int io_threads, std::size_t batch_size = 1 << 16) {
  CsvEventReader reader(p, {.batch_size = batch_size, .io_threads = io_threads});
  return read_through([&](EventBuffer& b) { return reader.read(b); });
}

std::size_t count(const Reading& r) {
  std::size_t n = 0;
  for (const auto& b : r.batches) n += b.size();
  return n;
}

/// Events in time order with jitter of up to `jitter_us` back (within the readers' tolerance).
EventBuffer make_events(std::size_t n, unsigned seed, int jitter_us = 0) {
  std::mt19937 rng(seed);
  EventBuffer events(n);
  std::int64_t t = 1'000'000;
  for (auto& e : events) {
    t += rng() % 4;
    const std::int64_t back = jitter_us > 0 && rng() % 50 == 0 ? rng() % static_cast<unsigned>(jitter_us) : 0;
    e = {t - back, static_cast<std::uint16_t>(rng() % 640), static_cast<std::uint16_t>(rng() % 480),
         static_cast<std::uint8_t>(rng() % 2)};
  }
  return events;
}

std::filesystem::path write_aedat4(const test::TempDir& dir, const std::string& name, Aedat4Compression c,
                                   const EventBuffer& events) {
  Aedat4Writer writer(dir / name, {.compression = c, .events_per_packet = 1000});
  std::vector<ImuSample> imu{{events.front().t, 0.1, 0.2, 0.3, 0.0, -9.81, 0.0}};
  for (std::size_t i = 0; i < events.size(); i += 7000) {  // IMU packets between the event packets
    writer.write_events(EventView(events).subspan(i, std::min<std::size_t>(7000, events.size() - i)));
    imu.front().t = events[i].t;
    writer.write_imu(imu);
  }
  writer.close();
  return dir / name;
}

TEST(ParallelAedat4, TheBundledFilesReadTheSameAtEachThreadCount) {
  for (const auto& p : {data_dir / "flight-tiny" / "events.aedat4", data_dir / "davis346-aestream" / "davis.aedat4"}) {
    const Reading one = read_aedat4(p, 1);
    EXPECT_TRUE(one.error.empty()) << one.error;
    EXPECT_GT(one.batches.size(), 1u) << p;
    EXPECT_EQ(read_aedat4(p, 2), one) << p;
    EXPECT_EQ(read_aedat4(p, 3), one) << p;
  }
}

TEST(ParallelAedat4, Lz4AndZstdFilesOfOurWriterReadTheSame) {
  test::TempDir dir;
  const EventBuffer events = make_events(60'000, 1, 900);
  for (const auto c : {Aedat4Compression::lz4, Aedat4Compression::zstd}) {
    const auto p = write_aedat4(dir, "f.aedat4", c, events);
    const Reading one = read_aedat4(p, 1);
    ASSERT_EQ(one.batches.size(), 60u);
    EXPECT_EQ(count(one), events.size());
    EXPECT_EQ(read_aedat4(p, 2), one);
    EXPECT_EQ(read_aedat4(p, 3), one);
    // The IMU, read while packets are decoded ahead, shares the file with the decoding threads.
    Aedat4Reader reader(p, {.io_threads = 3});
    EventBuffer batch;
    ASSERT_TRUE(reader.read_events(batch));
    EXPECT_EQ(reader.read_imu().size(), 9u);
    EXPECT_EQ(batch, one.batches.front());
    ASSERT_TRUE(reader.read_events(batch));
    EXPECT_EQ(batch, one.batches[1]);
  }
}

class DamagedInTheMiddle : public ::testing::Test {
protected:
  void SetUp() override {
    good_ = write_aedat4(dir_, "good.aedat4", Aedat4Compression::lz4, make_events(40'000, 2));
    Aedat4Reader reader(good_);
    for (const auto& p : reader.packets()) {
      if (p.stream_id == 0) events_.push_back(p);
    }
    bytes_ = test::read_text(good_);
  }
  std::filesystem::path damaged(std::size_t packet, std::int64_t from, std::int64_t to) {
    std::string b = bytes_;
    const auto& p = events_[packet];
    for (std::int64_t i = from; i < to; ++i) b[static_cast<std::size_t>(p.body_offset + i)] ^= 0x5a;
    return dir_.write("bad.aedat4", b);
  }
  test::TempDir dir_;
  std::filesystem::path good_;
  std::vector<Aedat4Packet> events_;
  std::string bytes_;
};

TEST_F(DamagedInTheMiddle, ACorruptPacketIsTheSameErrorAfterTheSameEvents) {
  const auto bad = damaged(20, 8, 40);
  const Reading one = read_aedat4(bad, 1);
  EXPECT_EQ(one.batches.size(), 20u);
  EXPECT_NE(one.error.find("byte " + std::to_string(events_[20].body_offset - 8) + ": damaged packet"),
            std::string::npos)
      << one.error;
  EXPECT_EQ(read_aedat4(bad, 3), one);
  EXPECT_EQ(read_aedat4(bad, 2), one);
  // Salvaged, the packet is skipped, counted and summarised alike.
  const Reading salvaged = read_aedat4(bad, 1, true);
  EXPECT_EQ(salvaged.batches.size(), 39u);
  EXPECT_NE(salvaged.error.find("1 damaged packet skipped"), std::string::npos) << salvaged.error;
  EXPECT_EQ(read_aedat4(bad, 3, true), salvaged);
}

TEST_F(DamagedInTheMiddle, ACutFileSalvagesTheSameAtEachThreadCount) {
  const std::string cut = bytes_.substr(0, static_cast<std::size_t>(events_[30].body_offset + 100));
  const auto p = dir_.write("cut.aedat4", cut);
  const Reading one = read_aedat4(p, 1, true);
  EXPECT_EQ(one.batches.size(), 30u);
  EXPECT_NE(one.error.find("truncated file"), std::string::npos) << one.error;
  EXPECT_EQ(read_aedat4(p, 3, true), one);
}

TEST_F(DamagedInTheMiddle, DroppingTheReaderMidFileOrAfterAnErrorDoesNotHang) {
  for (int threads : {2, 3}) {
    {
      Aedat4Reader reader(good_, {.io_threads = threads});
      EventBuffer batch;
      ASSERT_TRUE(reader.read_events(batch));  // the other packets are being decoded as it goes
    }
    const auto bad = damaged(3, 8, 40);
    Aedat4Reader reader(bad, {.io_threads = threads});
    EventBuffer batch;
    EXPECT_THROW(while (reader.read_events(batch)){}, InputError);
  }
}

TEST_F(DamagedInTheMiddle, SeekingMidFileReadsTheSameAsOneThread) {
  Aedat4Reader one(good_), three(good_, {.io_threads = 3});
  EventBuffer a, b;
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(one.read_events(a) && three.read_events(b));
  const std::int64_t t = events_[25].t_start + 7;
  one.seek_events(t);
  three.seek_events(t);
  const Reading rest_one = read_through([&](EventBuffer& e) { return one.read_events(e); });
  EXPECT_GE(rest_one.batches.front().front().t, t);
  EXPECT_LT(rest_one.batches.front().front().t, t + 4);
  EXPECT_EQ(read_through([&](EventBuffer& e) { return three.read_events(e); }), rest_one);
}

TEST(ParallelAedat4, ABadThreadCountIsAConfigError) {
  EXPECT_THROW(Aedat4Reader(data_dir / "flight-tiny" / "events.aedat4", {.io_threads = 0}), ConfigError);
  EXPECT_THROW(EventFileReader(data_dir / "sample_events.csv", {.io_threads = 65}), ConfigError);
}

/// A text file of `events` over several 512 KiB pieces, with comments, blank lines and CRLF.
std::string text_of(const EventBuffer& events, bool txt) {
  std::string s = txt ? "# t x y p\n" : "t,x,y,p\n";
  char line[64];
  for (std::size_t i = 0; i < events.size(); ++i) {
    const Event& e = events[i];
    if (txt) {
      std::snprintf(line, sizeof line, "%lld.%06lld %d %d %d", static_cast<long long>(e.t / 1'000'000),
                    static_cast<long long>(e.t % 1'000'000), e.x, e.y, e.polarity);
    } else {
      std::snprintf(line, sizeof line, "%lld,%d,%d,%d", static_cast<long long>(e.t), e.x, e.y, e.polarity);
    }
    s += line;
    s += i % 997 == 0 ? "\r\n" : "\n";
    if (i % 5003 == 0) s += "\n# a comment\n";
  }
  return s;
}

TEST(ParallelText, CsvAndTxtReadTheSameBatchesAtEachThreadCount) {
  test::TempDir dir;
  const EventBuffer events = make_events(150'000, 3, 900);  // some clamped: those pieces are parsed again
  for (const bool txt : {false, true}) {
    const auto p = dir.write(txt ? "e.txt" : "e.csv", text_of(events, txt));
    ASSERT_GT(std::filesystem::file_size(p), 4u << 19);
    for (const std::size_t batch : {std::size_t{1} << 16, std::size_t{777}}) {
      const Reading one = read_text_file(p, 1, batch);
      EXPECT_TRUE(one.error.empty()) << one.error;
      EXPECT_EQ(count(one), events.size());
      EXPECT_EQ(read_text_file(p, 2, batch), one);
      EXPECT_EQ(read_text_file(p, 3, batch), one);
    }
    CsvEventReader one(p), three(p, {.io_threads = 3});
    read_all(one);
    read_all(three);
    EXPECT_GT(one.events_reordered(), 0);
    EXPECT_EQ(three.events_reordered(), one.events_reordered());
    EXPECT_EQ(three.events_read(), one.events_read());
  }
}

TEST(ParallelText, ABadLineIsTheSameErrorAtTheSameLine) {
  test::TempDir dir;
  std::string text = text_of(make_events(100'000, 4), false);
  std::size_t at = text.size() / 2;
  at = text.find('\n', at) + 1;
  text.insert(at, "12,13,oops,1\n");
  const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n');
  const auto p = dir.write("bad.csv", text);
  const Reading one = read_text_file(p, 1, 5000);
  EXPECT_NE(one.error.find(":" + std::to_string(line) + ": bad y"), std::string::npos) << one.error;
  EXPECT_GT(one.batches.size(), 5u);
  EXPECT_EQ(read_text_file(p, 2, 5000), one);
  EXPECT_EQ(read_text_file(p, 3, 5000), one);
  // A time that goes back too far is found the same way, in the row order.
  text.erase(at, 13);
  text.insert(at, "5,1,1,1\n");
  const auto back = dir.write("back.csv", text);
  const Reading back_one = read_text_file(back, 1, 5000);
  EXPECT_NE(back_one.error.find(":" + std::to_string(line) + ": timestamp 5 us goes back"), std::string::npos)
      << back_one.error;
  EXPECT_EQ(read_text_file(back, 3, 5000), back_one);
}

TEST(ParallelText, ALineTooLongIsTheSameErrorAtEachThreadCount) {
  test::TempDir dir;
  std::string text = text_of(make_events(40'000, 5), true);
  text += std::string(std::size_t{3} << 20, '1') + "\n1.5 1 1 1\n";
  const auto p = dir.write("long.txt", text);
  const Reading one = read_text_file(p, 1);
  EXPECT_NE(one.error.find("line longer than"), std::string::npos) << one.error;
  EXPECT_EQ(read_text_file(p, 3), one);
}

TEST(ParallelText, DroppingTheReaderMidFileDoesNotHang) {
  test::TempDir dir;
  const auto p = dir.write("e.csv", text_of(make_events(100'000, 6), false));
  CsvEventReader reader(p, {.batch_size = 100, .io_threads = 3});
  EventBuffer batch;
  ASSERT_TRUE(reader.read(batch));
  EXPECT_EQ(batch.size(), 100u);
}

TEST(ParallelText, SmallFilesAndTextInMemoryReadAsWithOneThread) {
  test::TempDir dir;
  for (const std::string text : {"", "t,x,y,p\n", "1.0 1 2 1", "# c\n\n1.0 1 2 1\n2.0 3 4 0", "t,x,y,p\n1,2,3,1"}) {
    const auto p = dir.write("s.txt", text);
    EXPECT_EQ(read_text_file(p, 3), read_text_file(p, 1)) << text;
    auto memory = CsvEventReader::from_text("s.txt", text, {.io_threads = 3});
    EXPECT_EQ(read_through([&](EventBuffer& b) { return memory.read(b); }), read_text_file(p, 1)) << text;
  }
}

}  // namespace
}  // namespace evalt
