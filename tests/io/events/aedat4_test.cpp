#include "evalt/io/events/aedat4.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>

#include <flatbuffers/flatbuffers.h>

#include "aedat4_schema_generated.h"
#include "evalt/core/error.hpp"
#include "evalt/io/events/event_file.hpp"
#include "evalt/io/events/event_file_info.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

const std::filesystem::path davis = std::filesystem::path(EVALT_DATA_DIR) / "davis346-aestream" / "davis.aedat4";

EventBuffer read_all(Aedat4Reader& reader) {
  EventBuffer all, batch;
  while (reader.read_events(batch)) all.insert(all.end(), batch.begin(), batch.end());
  return all;
}

EventBuffer make_events(std::size_t n, unsigned seed, int w = 640, int h = 480) {
  std::mt19937 rng(seed);
  EventBuffer events(n);
  std::int64_t t = 1'700'000'000'000'000;
  for (auto& e : events) {
    t += rng() % 5;
    e = {t, static_cast<std::uint16_t>(rng() % static_cast<unsigned>(w)),
         static_cast<std::uint16_t>(rng() % static_cast<unsigned>(h)), static_cast<std::uint8_t>(rng() % 2)};
  }
  return events;
}

std::vector<ImuSample> make_imu(std::size_t n) {
  std::vector<ImuSample> imu;
  for (std::size_t i = 0; i < n; ++i) {
    const double k = static_cast<double>(i);
    imu.push_back(
        {1'700'000'000'000'000 + static_cast<std::int64_t>(i) * 1250, 0.01 * k, -0.5, 1.5, 0.2, -9.81, 0.3 * k});
  }
  return imu;
}

std::string bytes_of(const std::filesystem::path& p) { return test::read_text(p); }

void write_bytes(const std::filesystem::path& p, const std::string& b) { std::ofstream(p, std::ios::binary) << b; }

/// Flips the bits of `mask` at byte `at` of the file, in place: twice restores it.
void flip_in_place(const std::filesystem::path& p, std::size_t at, int mask) {
  std::fstream f(p, std::ios::binary | std::ios::in | std::ios::out);
  char c = 0;
  f.seekg(static_cast<std::streamoff>(at));
  f.get(c);
  f.seekp(static_cast<std::streamoff>(at));
  f.put(static_cast<char>(c ^ mask));
}

std::string error_of(const std::filesystem::path& p, Aedat4ReaderConfig c = {}) {
  try {
    Aedat4Reader reader(p, c);
    read_all(reader);
    reader.read_imu();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Aedat4Reader, RealDavisRecordingHasItsPublishedContents) {
  ASSERT_TRUE(std::filesystem::exists(davis)) << "bundled recording missing: " << davis;
  Aedat4Reader reader(davis);
  EXPECT_EQ(reader.compression(), Aedat4Compression::lz4);
  EXPECT_TRUE(reader.has_data_table());
  ASSERT_EQ(reader.streams().size(), 4u);
  EXPECT_EQ(reader.streams()[0].type, "EVTS");
  EXPECT_EQ(reader.streams()[0].resolution, cv::Size(346, 260));
  EXPECT_EQ(reader.streams()[0].source, "DAVIS346_00000104");
  EXPECT_EQ(reader.streams()[1].type, "FRME");
  EXPECT_EQ(reader.streams()[2].type, "IMUS");
  EXPECT_EQ(reader.streams()[3].type, "TRIG");
  ASSERT_EQ(reader.packets().size(), 40u);
  int per_stream[4] = {};
  for (const auto& p : reader.packets()) ++per_stream[p.stream_id];
  EXPECT_EQ(per_stream[0], 13);
  EXPECT_EQ(per_stream[1], 3);
  EXPECT_EQ(per_stream[2], 13);
  EXPECT_EQ(per_stream[3], 11);

  const EventBuffer events = read_all(reader);
  ASSERT_EQ(events.size(), 117667u);
  std::int64_t on = 0;
  int max_x = 0, max_y = 0;
  for (const auto& e : events) {
    on += e.polarity;
    max_x = std::max<int>(max_x, e.x);
    max_y = std::max<int>(max_y, e.y);
  }
  EXPECT_EQ(on, 72363);
  EXPECT_EQ(events.front().t, 1633953690975950);
  EXPECT_EQ(events.back().t, 1633953691105949);
  EXPECT_EQ(max_x, 345);
  EXPECT_EQ(max_y, 259);

  const auto imu = reader.read_imu();
  ASSERT_EQ(imu.size(), 130u);
  double ay = 0, gx = 0;
  for (const auto& s : imu) {
    ay += s.ay;
    gx += s.gx;
  }
  // DV stores g and deg/s; we hand out m/s^2 and rad/s.
  EXPECT_NEAR(ay / 130, -0.99 * 9.81, 0.1);
  EXPECT_NEAR(gx / 130, 5.7 * std::numbers::pi / 180, 0.01);
  EXPECT_FALSE(reader.read_triggers().empty());
}

/// `bytes` with its IOHeader rebuilt to declare the data table at `table_position` (same
/// streams and compression); the packets move with the header's new size.
std::string with_table_position(const std::string& bytes, std::int64_t table_position) {
  std::uint32_t size = 0;
  std::memcpy(&size, bytes.data() + 14, 4);
  std::vector<std::uint64_t> aligned((size + 4) / 8 + 1);  // flatbuffers reads aligned words
  std::memcpy(aligned.data(), bytes.data() + 14, size + 4);
  const auto* old = flatbuffers::GetSizePrefixedRoot<aedat4::fb::IoHeader>(aligned.data());
  flatbuffers::FlatBufferBuilder fbb;
  fbb.ForceDefaults(true);
  const auto info = fbb.CreateString(old->info_node()->str());
  fbb.FinishSizePrefixed(aedat4::fb::CreateIoHeader(fbb, old->compression(), table_position, info), "IOHE");
  EXPECT_EQ(fbb.GetSize(), size + 4) << "the packets' offsets would move";
  return bytes.substr(0, 14) + std::string(reinterpret_cast<const char*>(fbb.GetBufferPointer()), fbb.GetSize()) +
         bytes.substr(18 + size);
}

TEST(Aedat4Reader, CutAtTheDataTableIsTruncatedUnlessSalvaged) {
  ASSERT_TRUE(std::filesystem::exists(davis)) << "bundled recording missing: " << davis;
  test::TempDir dir;
  // Every packet whole, the declared table gone: a truncated file, not a complete one.
  std::string b = bytes_of(davis);
  b.resize(1190063);
  write_bytes(dir / "cut.aedat4", b);
  EXPECT_NE(error_of(dir / "cut.aedat4")
                .find("byte 1190063: truncated file: it ends here, but its header declares the data table at byte "
                      "1190063 (--salvage"),
            std::string::npos)
      << error_of(dir / "cut.aedat4");
  EXPECT_THROW(describe_event_file(dir / "cut.aedat4"), InputError);
  // Salvaging, the scan finds the packets that the table lists.
  Aedat4Reader scanned(dir / "cut.aedat4", {.salvage = true}), indexed(davis);
  EXPECT_FALSE(scanned.has_data_table());
  ASSERT_EQ(scanned.packets().size(), indexed.packets().size());
  for (std::size_t i = 0; i < scanned.packets().size(); ++i) {
    EXPECT_EQ(scanned.packets()[i].body_offset, indexed.packets()[i].body_offset);
    EXPECT_EQ(scanned.packets()[i].size, indexed.packets()[i].size);
  }
  EXPECT_EQ(read_all(scanned), read_all(indexed));
  EXPECT_EQ(scanned.salvage_summary(),
            "salvaged 117667 events from 13 whole event packets; byte 1190063: truncated file: it ends here, but its "
            "header declares the data table at byte 1190063, so the packets were found by a linear scan");
  EXPECT_TRUE(indexed.salvage_summary().empty());
  const EventFileInfo info = describe_event_file(dir / "cut.aedat4", {.salvage = true});
  EXPECT_EQ(info.event_count, 117667);
  EXPECT_NE(info.salvaged.find("truncated file"), std::string::npos);
}

TEST(Aedat4Reader, NoTableDeclaredIsScannedWithoutComplaint) {
  // Position -1 means no table was written (a recording that was never closed): nothing
  // to miss, and its packets are found by scanning.
  test::TempDir dir;
  std::string b = bytes_of(davis);
  b.resize(1190063);
  write_bytes(dir / "open.aedat4", with_table_position(b, -1));
  Aedat4Reader reader(dir / "open.aedat4"), indexed(davis);
  EXPECT_FALSE(reader.has_data_table());
  EXPECT_EQ(read_all(reader), read_all(indexed));
  EXPECT_TRUE(reader.salvage_summary().empty());
  EXPECT_EQ(describe_event_file(dir / "open.aedat4").event_count, 117667);
  // Any other position outside the file's packets is damage to the header; salvage scans.
  write_bytes(dir / "inside.aedat4", with_table_position(b, 20));
  EXPECT_NE(error_of(dir / "inside.aedat4").find("byte 14: damaged header: it puts the data table at byte 20"),
            std::string::npos);
  Aedat4Reader salvaged(dir / "inside.aedat4", {.salvage = true}), whole(davis);
  EXPECT_EQ(read_all(salvaged), read_all(whole));
}

TEST(Aedat4Reader, NoFlipInTheDataTableChangesWhatIsRead) {
  // Property: a flipped bit anywhere in the data table is an error, or the file reads exactly as
  // before. The table's entries are checked against the packet headers when the file opens,
  // and against the packets' contents when they are decoded. (DV writes LZ4 frames without a
  // checksum, so the table itself decodes when damaged.)
  const std::string good = bytes_of(davis);
  const std::size_t table = 1'190'063;  // the recording's data table (see data/README.md)
  test::TempDir dir;
  const auto path = dir / "flipped.aedat4";
  const EventFileInfo reference = describe_event_file(davis, {.decode = true});
  int readable = 0;
  write_bytes(path, good);
  for (std::size_t at = table; at < good.size(); ++at) {
    const int mask = 1 << (at % 8);
    flip_in_place(path, at, mask);
    try {
      const EventFileInfo info = describe_event_file(path, {.decode = true});
      ASSERT_EQ(info.event_count, reference.event_count) << "byte " << at;
      ASSERT_EQ(info.on_count, reference.on_count) << "byte " << at;
      ASSERT_EQ(info.first_t, reference.first_t) << "byte " << at;
      ASSERT_EQ(info.last_t, reference.last_t) << "byte " << at;
      ASSERT_EQ(info.imu_samples, reference.imu_samples) << "byte " << at;
      ++readable;
    } catch (const InputError&) {}
    flip_in_place(path, at, mask);
  }
  EXPECT_GT(readable, 0);  // flips in what is not checked (the frames' entries) still read
}

TEST(Aedat4Reader, TheUndecodedCountIsTheTablesButBounded) {
  // Without decoding, `info` reports the table: a flip cannot make an absurd count.
  const std::string good = bytes_of(davis);
  test::TempDir dir;
  const auto path = dir / "flipped.aedat4";
  write_bytes(path, good);
  int readable = 0;
  for (std::size_t at = 1'190'063; at < good.size(); ++at) {
    flip_in_place(path, at, 64);
    try {
      const EventFileInfo info = describe_event_file(path);
      ASSERT_GE(info.event_count, 0) << "byte " << at;
      ASSERT_LE(info.event_count, 40ll << 30) << "byte " << at;  // 40 packets of at most 1 GiB
      ++readable;
    } catch (const InputError&) {}
    flip_in_place(path, at, 64);
  }
  EXPECT_GT(readable, 0);
}

TEST(Aedat4Writer, RoundTripsEveryFieldWithEachCompression) {
  test::TempDir dir;
  const EventBuffer events = make_events(50'000, 1);
  const auto imu = make_imu(300);
  for (const auto c : {Aedat4Compression::none, Aedat4Compression::lz4, Aedat4Compression::lz4_high,
                       Aedat4Compression::zstd, Aedat4Compression::zstd_high}) {
    const auto path = dir / ("rt-" + std::string(to_string(c)) + ".aedat4");
    Aedat4Writer writer(path, {.compression = c, .resolution = {640, 480}, .events_per_packet = 7'000});
    writer.write_events(EventView(events).subspan(0, 12'345));
    writer.write_imu(imu);
    writer.write_events(EventView(events).subspan(12'345));
    EXPECT_FALSE(std::filesystem::exists(path));
    writer.close();

    Aedat4Reader reader(path);
    EXPECT_EQ(reader.compression(), c);
    EXPECT_TRUE(reader.has_data_table()) << to_string(c);
    ASSERT_NE(reader.event_stream(), nullptr);
    EXPECT_EQ(reader.event_stream()->resolution, cv::Size(640, 480));
    EXPECT_EQ(read_all(reader), events) << to_string(c);
    const auto back = reader.read_imu();
    ASSERT_EQ(back.size(), imu.size());
    for (std::size_t i = 0; i < imu.size(); ++i) {
      EXPECT_EQ(back[i].t, imu[i].t);
      EXPECT_NEAR(back[i].gx, imu[i].gx, 1e-6 * (1 + std::abs(imu[i].gx)));  // stored as float
      EXPECT_NEAR(back[i].az, imu[i].az, 1e-5 * (1 + std::abs(imu[i].az)));
      EXPECT_NEAR(back[i].ay, -9.81, 1e-5);
    }
    const auto info = describe_event_file(path);
    EXPECT_EQ(info.event_count, 50'000);
    EXPECT_EQ(info.first_t, events.front().t);
    EXPECT_EQ(info.last_t, events.back().t);
    EXPECT_EQ(info.imu_samples, 300);
  }
}

TEST(Aedat4Reader, AnImuSampleNoSensorReportsIsBadInputAtItsPacket) {
  test::TempDir dir;
  auto imu = make_imu(20);
  imu[7].gx = 1e4;  // rad/s: 570,000 deg/s, a hundred times any MEMS gyro's range
  Aedat4Writer writer(dir / "imu.aedat4", {.resolution = {640, 480}});
  writer.write_events(EventView(make_events(100, 4)));
  writer.write_imu(imu);
  writer.close();
  Aedat4Reader reader(dir / "imu.aedat4");
  const std::string message = test::error_of([&] { reader.read_imu(); });
  EXPECT_NE(message.find(": byte "), std::string::npos) << message;
  EXPECT_NE(message.find("IMU sample: gx 10000 rad/s is beyond +-70"), std::string::npos) << message;
}

TEST(Aedat4Reader, SeeksByTime) {
  test::TempDir dir;
  const EventBuffer events = make_events(30'000, 2);
  Aedat4Writer writer(dir / "s.aedat4", {.events_per_packet = 1000});
  writer.write_events(events);
  writer.close();
  Aedat4Reader reader(dir / "s.aedat4");
  const std::int64_t t = events[17'500].t;
  reader.seek_events(t);
  EventBuffer batch;
  ASSERT_TRUE(reader.read_events(batch));
  EXPECT_EQ(batch.front().t, t);
  const auto first =
      std::lower_bound(events.begin(), events.end(), t, [](const Event& e, std::int64_t v) { return e.t < v; });
  EXPECT_EQ(batch.front(), *first);
}

class DamagedAedat4 : public ::testing::Test {
protected:
  void SetUp() override {
    events_ = make_events(5'000, 3, 128, 96);
    Aedat4Writer writer(dir_ / "good.aedat4", {.resolution = {128, 96}, .events_per_packet = 1000});
    writer.write_events(events_);
    writer.write_imu(make_imu(50));
    writer.close();
    good_ = bytes_of(dir_ / "good.aedat4");
    Aedat4Reader reader(dir_ / "good.aedat4");
    packets_ = reader.packets();
  }
  std::filesystem::path with(const std::string& bytes) {
    write_bytes(dir_ / "bad.aedat4", bytes);
    return dir_ / "bad.aedat4";
  }
  test::TempDir dir_;
  EventBuffer events_;
  std::string good_;
  std::vector<Aedat4Packet> packets_;
};

TEST_F(DamagedAedat4, NotAnAedat4File) {
  EXPECT_NE(error_of(with("t,x,y,p\n1,2,3,1\n4,5,6,0\n")).find("byte 0: not an AEDAT 4.0 file"), std::string::npos);
  EXPECT_NE(error_of(with("")).find("byte 0: too short"), std::string::npos);
}

TEST_F(DamagedAedat4, TruncatedInsideAPacket) {
  // Cut in the middle of the third packet: the declared table is gone, so the file is short.
  const auto& p = packets_[2];
  const std::string cut = good_.substr(0, static_cast<std::size_t>(p.body_offset + p.size / 2));
  std::string message = error_of(with(cut));
  EXPECT_NE(message.find("byte " + std::to_string(cut.size()) + ": truncated file"), std::string::npos) << message;
  // Asked to, the reader skips the broken tail and reads the two whole packets.
  Aedat4Reader lenient(dir_ / "bad.aedat4", {.salvage = true});
  EXPECT_EQ(read_all(lenient).size(), 2000u);
  EXPECT_EQ(lenient.damaged_packets(), 1);
  // A recording that declares no table is scanned: the scan finds the cut packet.
  message = error_of(with(with_table_position(cut, -1)));
  EXPECT_NE(message.find("byte " + std::to_string(p.body_offset - 8) + ": packet of"), std::string::npos) << message;
  EXPECT_NE(message.find("runs past the end"), std::string::npos) << message;
}

TEST_F(DamagedAedat4, CorruptPacketBody) {
  std::string b = good_;
  const auto& p = packets_[1];
  for (int i = 8; i < 40; ++i) b[static_cast<std::size_t>(p.body_offset + i)] ^= 0x5a;
  const std::string message = error_of(with(b));
  EXPECT_NE(message.find("byte " + std::to_string(p.body_offset - 8) + ": damaged packet"), std::string::npos)
      << message;
  Aedat4Reader lenient(dir_ / "bad.aedat4", {.salvage = true});
  EXPECT_EQ(read_all(lenient).size(), 4000u);
  EXPECT_EQ(lenient.damaged_packets(), 1);
}

TEST_F(DamagedAedat4, WrongSizeFieldWithoutATable) {
  std::string b = with_table_position(
      good_.substr(0, static_cast<std::size_t>(packets_.back().body_offset + packets_.back().size)), -1);
  const std::int32_t huge = 1 << 30;
  std::memcpy(&b[static_cast<std::size_t>(packets_[0].body_offset - 4)], &huge, 4);
  EXPECT_NE(error_of(with(b)).find("runs past the end"), std::string::npos);
  const std::int32_t negative = -5;
  std::memcpy(&b[static_cast<std::size_t>(packets_[0].body_offset - 4)], &negative, 4);
  EXPECT_NE(error_of(with(b)).find("packet of -5 bytes"), std::string::npos);
}

TEST_F(DamagedAedat4, UnknownStreamIdWithoutATable) {
  std::string b = with_table_position(
      good_.substr(0, static_cast<std::size_t>(packets_.back().body_offset + packets_.back().size)), -1);
  const std::int32_t id = 9;
  std::memcpy(&b[static_cast<std::size_t>(packets_[0].body_offset - 8)], &id, 4);
  EXPECT_NE(error_of(with(b)).find("unknown stream id 9"), std::string::npos);
}

TEST_F(DamagedAedat4, DamagedDataTableIsAnErrorUnlessSalvaged) {
  std::string b = good_;
  const std::int64_t table = packets_.back().body_offset + packets_.back().size;
  for (std::size_t i = static_cast<std::size_t>(table) + 4; i < b.size(); ++i) b[i] = 'x';
  const std::string message = error_of(with(b));
  EXPECT_NE(message.find("byte " + std::to_string(table) + ": damaged data table: it does not decompress"),
            std::string::npos)
      << message;
  Aedat4Reader reader(with(b), {.salvage = true});
  EXPECT_FALSE(reader.has_data_table());
  EXPECT_EQ(read_all(reader), events_);
  EXPECT_NE(reader.salvage_summary().find("salvaged 5000 events from 5 whole event packets; byte " +
                                          std::to_string(table) + ": damaged data table"),
            std::string::npos)
      << reader.salvage_summary();
}

TEST_F(DamagedAedat4, CutAtAPacketBoundaryIsTruncatedUnlessSalvaged) {
  // `head -c` at the end of the second packet: everything left is whole, but the table is gone.
  const std::size_t cut = static_cast<std::size_t>(packets_[1].body_offset + packets_[1].size);
  const std::string message = error_of(with(good_.substr(0, cut)));
  EXPECT_NE(message.find("byte " + std::to_string(cut) + ": truncated file"), std::string::npos) << message;
  Aedat4Reader reader(dir_ / "bad.aedat4", {.salvage = true});
  EXPECT_EQ(read_all(reader), EventBuffer(events_.begin(), events_.begin() + 2000));
  EXPECT_EQ(reader.salvage_summary().rfind(
                "salvaged 2000 events from 2 whole event packets; byte " + std::to_string(cut) + ": truncated file", 0),
            0u)
      << reader.salvage_summary();
}

TEST_F(DamagedAedat4, HeaderThatDeclaresNoEventStream) {
  // Damage to the XML can leave no stream at all: the packets then belong to nothing.
  flatbuffers::FlatBufferBuilder fbb;
  fbb.ForceDefaults(true);
  const auto info =
      fbb.CreateString("<dv version=\"2.0\"><node name=\"outInfo\" path=\"/mainloop/output/\"></node></dv>");
  fbb.FinishSizePrefixed(aedat4::fb::CreateIoHeader(fbb, aedat4::fb::Compression::Lz4, -1, info), "IOHE");
  const std::string header(reinterpret_cast<const char*>(fbb.GetBufferPointer()), fbb.GetSize());
  const std::string packets = good_.substr(static_cast<std::size_t>(packets_[0].body_offset - 8),
                                           static_cast<std::size_t>(packets_[1].body_offset - packets_[0].body_offset));
  EXPECT_NE(error_of(with("#!AER-DAT4.0\r\n" + header + packets)).find("unknown stream id 0"), std::string::npos);
  // Without packets it reads, but it is no event file.
  EXPECT_NO_THROW(Aedat4Reader(with("#!AER-DAT4.0\r\n" + header)));
  try {
    EventFileReader reader(with("#!AER-DAT4.0\r\n" + header));
    ADD_FAILURE() << "a file without an event stream was opened as events";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the header declares no event stream"), std::string::npos) << e.what();
  }
}

/// Rebuilds an uncompressed file's data table with `edit` applied to its entries.
class EditedDataTable : public ::testing::Test {
protected:
  void SetUp() override {
    events_ = make_events(4'000, 5, 128, 96);
    Aedat4Writer writer(dir_ / "good.aedat4",
                        {.compression = Aedat4Compression::none, .resolution = {128, 96}, .events_per_packet = 1000});
    writer.write_events(events_);
    writer.write_imu(make_imu(20));
    writer.close();
    good_ = bytes_of(dir_ / "good.aedat4");
    entries_ = Aedat4Reader(dir_ / "good.aedat4").packets();
  }
  std::filesystem::path with_entries(const std::vector<Aedat4Packet>& entries) {
    const std::int64_t table = entries_.back().body_offset + entries_.back().size;
    flatbuffers::FlatBufferBuilder b;
    std::vector<flatbuffers::Offset<aedat4::fb::FileDataDefinition>> out;
    for (const Aedat4Packet& p : entries) {
      const aedat4::fb::PacketHeader header(p.stream_id, p.size);
      out.push_back(aedat4::fb::CreateFileDataDefinition(b, p.body_offset, &header, p.elements, p.t_start, p.t_end));
    }
    b.FinishSizePrefixed(aedat4::fb::CreateFileDataTable(b, b.CreateVector(out)), "FTAB");
    write_bytes(dir_ / "edited.aedat4",
                good_.substr(0, static_cast<std::size_t>(table)) +
                    std::string(reinterpret_cast<const char*>(b.GetBufferPointer()), b.GetSize()));
    return dir_ / "edited.aedat4";
  }
  test::TempDir dir_;
  EventBuffer events_;
  std::string good_;
  std::vector<Aedat4Packet> entries_;
};

TEST_F(EditedDataTable, TheUneditedTableReadsBack) {
  Aedat4Reader reader(with_entries(entries_));
  EXPECT_TRUE(reader.has_data_table());
  EXPECT_EQ(read_all(reader), events_);
}

TEST_F(EditedDataTable, AnotherDeclaredStreamIsCaughtOnOpening) {
  // Entry 1 (events) relabelled as the IMU stream: the events would silently vanish.
  auto e = entries_;
  e[1].stream_id = 1;
  const std::string message = error_of(with_entries(e));
  EXPECT_NE(
      message.find("damaged data table: entry 1: says stream 1, " + std::to_string(e[1].size) +
                   " bytes, but the packet header at byte " + std::to_string(e[1].body_offset - 8) + " says stream 0"),
      std::string::npos)
      << message;
}

TEST_F(EditedDataTable, ACountOrTimeThatDisagreesWithThePacket) {
  for (int field = 0; field < 3; ++field) {
    auto e = entries_;
    if (field == 0) e[2].elements -= 1;
    if (field == 1) e[2].t_start += 1;
    if (field == 2) e[2].t_end -= 1;
    const std::string message = error_of(with_entries(e));
    EXPECT_NE(message.find("byte " + std::to_string(e[2].body_offset - 8) +
                           ": damaged packet or data table: the packet holds 1000 elements"),
              std::string::npos)
        << field << ": " << message;
    Aedat4Reader salvaged(dir_ / "edited.aedat4", {.salvage = true});
    EXPECT_EQ(read_all(salvaged).size(), 3000u);
    EXPECT_EQ(salvaged.damaged_packets(), 1);
  }
  auto e = entries_;
  e[4].elements = 21;  // the IMU packet
  EXPECT_NE(error_of(with_entries(e)).find("the packet holds 20 elements"), std::string::npos);
}

TEST_F(EditedDataTable, EventPacketsOutOfTimeOrder) {
  auto e = entries_;
  std::swap(e[0].t_start, e[3].t_start);
  std::swap(e[0].t_end, e[3].t_end);
  EXPECT_NE(error_of(with_entries(e)).find("entry 1: event packet starts at"), std::string::npos)
      << error_of(with_entries(e));
}

TEST_F(EditedDataTable, EntriesThatDoNotTileTheFile) {
  auto e = entries_;
  e.erase(e.begin() + 1);
  EXPECT_NE(error_of(with_entries(e)).find("entry 1: packet body at byte"), std::string::npos);
  e = entries_;
  e.pop_back();
  EXPECT_NE(error_of(with_entries(e)).find("not where the table starts"), std::string::npos);
  // An offset at the end of int64's range: the check must not overflow (UBSan in the asan preset).
  e = entries_;
  e[0].body_offset = std::numeric_limits<std::int64_t>::min();
  EXPECT_NE(error_of(with_entries(e)).find("entry 0: packet body at byte -9223372036854775808"), std::string::npos);
}

TEST_F(EditedDataTable, SalvageReadsPastAPacketWhoseTimeRunsBack) {
  // One corrupted timestamp (DV's frames carry no checksum) costs its packet, not the file;
  // the packets after it are read as if it had never been there.
  std::string b = good_;
  const Aedat4Packet& p = entries_[1];
  // The uncompressed event vector ends the packet: 16 bytes per event, t first.
  const std::size_t at = static_cast<std::size_t>(p.body_offset + p.size) - 16 * 500;  // event 1500
  std::int64_t t = 0;
  std::memcpy(&t, &b[at], 8);
  ASSERT_EQ(t, events_[1500].t) << "the uncompressed layout changed";
  t -= 5'000'000;
  std::memcpy(&b[at], &t, 8);
  write_bytes(dir_ / "edited.aedat4", b);
  EXPECT_NE(error_of(dir_ / "edited.aedat4").find("goes back 4999998 us"), std::string::npos)
      << error_of(dir_ / "edited.aedat4");
  Aedat4Reader salvaged(dir_ / "edited.aedat4", {.salvage = true});
  EventBuffer expected(events_.begin(), events_.begin() + 1000);
  expected.insert(expected.end(), events_.begin() + 2000, events_.end());
  EXPECT_EQ(read_all(salvaged), expected);
  EXPECT_EQ(salvaged.damaged_packets(), 1);
}

TEST(Aedat4Writer, NoFlipInAPacketChangesWhatIsRead) {
  // The format has no checksum; ours come from the frames (LZ4 content checksum, ZSTD checksum
  // flag). Without them a flip in an LZ4 literal decodes into another event without any error.
  // A flip can still leave the content as it was (a match offset into repeating bytes): then
  // the events are the same.
  test::TempDir dir;
  const EventBuffer events = make_events(3'000, 9, 128, 96);
  std::mt19937 rng(4);
  for (const auto c : {Aedat4Compression::lz4, Aedat4Compression::zstd}) {
    const auto path = dir / "c.aedat4";
    Aedat4Writer writer(path, {.compression = c, .resolution = {128, 96}, .events_per_packet = 3000});
    writer.write_events(events);
    writer.close();
    const std::string good = bytes_of(path);
    const Aedat4Packet p = Aedat4Reader(path).packets().at(0);
    int detected = 0;
    for (int trial = 0; trial < 300; ++trial) {
      std::string b = good;
      const std::size_t at = static_cast<std::size_t>(p.body_offset) + rng() % static_cast<std::size_t>(p.size);
      b[at] = static_cast<char>(b[at] ^ (1 << (rng() % 8)));
      write_bytes(dir / "flipped.aedat4", b);
      try {
        Aedat4Reader reader(dir / "flipped.aedat4");
        ASSERT_EQ(read_all(reader), events) << to_string(c) << " byte " << at;
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("damaged packet"), std::string::npos) << e.what();
        ++detected;
      }
    }
    EXPECT_GT(detected, 150) << to_string(c);
  }
}

TEST_F(DamagedAedat4, UnknownCompressionAndDamagedHeader) {
  flatbuffers::FlatBufferBuilder fbb;
  fbb.ForceDefaults(true);
  const auto info = fbb.CreateString("<dv></dv>");
  fbb.FinishSizePrefixed(aedat4::fb::CreateIoHeader(fbb, static_cast<aedat4::fb::Compression>(7), -1, info), "IOHE");
  const std::string header(reinterpret_cast<const char*>(fbb.GetBufferPointer()), fbb.GetSize());
  EXPECT_NE(error_of(with("#!AER-DAT4.0\r\n" + header)).find("byte 14: unknown compression type 7"), std::string::npos);
  std::string b = good_;
  b[20] ^= 0x7f;  // inside the header's flatbuffer
  EXPECT_NE(error_of(with(b)).find("byte 14"), std::string::npos);
}

TEST_F(DamagedAedat4, EventOutsideTheDeclaredSensor) {
  test::TempDir dir;
  // Declared 64x48, events up to 127x95.
  Aedat4Writer writer(dir / "wide.aedat4", {.compression = Aedat4Compression::none, .resolution = {64, 48}});
  writer.write_events(events_);
  writer.close();
  EXPECT_NE(error_of(dir / "wide.aedat4").find("outside the 64x48 sensor"), std::string::npos);
}

TEST_F(DamagedAedat4, ThousandsOfMutationsNeverCrash) {
  // Property: any damage gives data or an InputError; nothing else, never a read past a buffer
  // (run under the asan preset for the memory half of that promise).
  std::mt19937 rng(77);
  int errors = 0, readable = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string b = good_;
    const int kind = trial % 4;
    if (kind == 0) {  // flip bytes anywhere
      for (int k = 0; k < 1 + static_cast<int>(rng() % 8); ++k) b[rng() % b.size()] = static_cast<char>(rng());
    } else if (kind == 1) {  // truncate
      b.resize(rng() % b.size());
    } else if (kind == 2) {  // flip in the header and the first packets, where structure lives
      for (int k = 0; k < 1 + static_cast<int>(rng() % 3); ++k)
        b[rng() % std::min<std::size_t>(b.size(), 600)] ^= static_cast<char>(1 + rng() % 255);
    } else {  // insert or delete a run
      const std::size_t at = rng() % b.size();
      if (rng() % 2)
        b.insert(at, std::string(1 + rng() % 16, static_cast<char>(rng())));
      else
        b.erase(at, 1 + rng() % 16);
    }
    for (const bool lenient : {false, true}) {
      try {
        Aedat4Reader reader(with(b), {.salvage = lenient});
        // A flipped digit in the header's XML may declare another size: check against it.
        const cv::Size declared = reader.event_stream() ? reader.event_stream()->resolution : cv::Size();
        for (const Event& e : read_all(reader)) {
          if (declared.width > 0) {
            ASSERT_LT(e.x, declared.width);
            ASSERT_LT(e.y, declared.height);
          }
        }
        reader.read_imu();
        reader.read_triggers();
        ++readable;
      } catch (const InputError&) {
        ++errors;
      }
    }
  }
  EXPECT_GT(errors, 100);
  EXPECT_GT(readable, 100);
}

TEST(Aedat4Reader, AMisalignedEventVectorIsDamage) {
  // Found by fuzzing: a packet whose 8-byte event structs sit at 4-byte alignment passes
  // flatbuffer verification; reading it is undefined (a trap where alignment is enforced).
  const auto input = std::filesystem::path(EVALT_DATA_DIR) / ".." / "tests" / "fuzz" / "regressions" / "aedat4" /
                     "misaligned_event_vector.aedat4";
  Aedat4Reader reader(input, {.salvage = true});
  EXPECT_TRUE(read_all(reader).empty());
  EXPECT_EQ(reader.damaged_packets(), 1);
}

TEST(Aedat4, CompressionNames) {
  EXPECT_EQ(parse_aedat4_compression("zstd-high"), Aedat4Compression::zstd_high);
  EXPECT_EQ(to_string(Aedat4Compression::lz4_high), "lz4-high");
  EXPECT_THROW(parse_aedat4_compression("gzip"), ConfigError);
}

}  // namespace
}  // namespace evalt
