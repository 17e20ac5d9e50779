// DV network streams: the bundled DAVIS346 recording's own event packets (written by DV), sent
// the way DV's network output sends them, must decode to exactly the events the file gives.
#include "evalt/io/events/aedat4_stream.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <thread>

#include <flatbuffers/flatbuffers.h>
#include <netinet/in.h>
#include <opencv2/core.hpp>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "aedat4_schema_generated.h"
#include "dv_network_header.hpp"
#include "evalt/core/error.hpp"
#include "evalt/io/events/aedat4.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

const std::filesystem::path davis = std::filesystem::path(EVALT_DATA_DIR) / "davis346-aestream" / "davis.aedat4";

std::string stream_xml(const std::string& type, int width, int height) {
  return test::dv_stream_xml(type, width, height, "LZ4", "DAVIS346_00000104");
}

std::string network_header(Aedat4Compression compression, const std::string& xml) {
  return test::dv_network_header(static_cast<aedat4::fb::Compression>(compression), xml);
}

struct Recording {
  std::string stream;  // header and the event packets, as DV's network output sends them
  EventBuffer events;  // what the file reader gives
  std::string imu_packet;
};

/// The recording's event packets, byte for byte as DV wrote them, after a network header.
const Recording& recording() {
  static const Recording r = [] {
    Recording out;
    const std::string file = test::read_text(davis);
    Aedat4Reader reader(davis);
    EXPECT_EQ(reader.compression(), Aedat4Compression::lz4);
    out.stream = network_header(reader.compression(), stream_xml("EVTS", 346, 260));
    for (const Aedat4Packet& p : reader.packets()) {
      const std::string bytes = file.substr(static_cast<std::size_t>(p.body_offset - 8), 8 + p.size);
      if (p.stream_id == reader.event_stream()->id) {
        out.stream += bytes;
      } else if (reader.imu_stream() != nullptr && p.stream_id == reader.imu_stream()->id) {
        out.imu_packet = bytes;
      }
    }
    EventBuffer batch;
    while (reader.read_events(batch)) out.events.insert(out.events.end(), batch.begin(), batch.end());
    return out;
  }();
  return r;
}

EventBuffer decode_in_pieces(const std::string& stream, unsigned seed, std::size_t max_piece) {
  Aedat4StreamDecoder decoder("test stream");
  std::mt19937 rng(seed);
  EventBuffer all, batch;
  for (std::size_t at = 0; at < stream.size();) {
    const std::size_t n = std::min<std::size_t>(stream.size() - at, 1 + rng() % max_piece);
    decoder.push(std::span(stream.data() + at, n));
    at += n;
    while (decoder.next(batch)) all.insert(all.end(), batch.begin(), batch.end());
  }
  EXPECT_EQ(decoder.pending_bytes(), 0u);
  EXPECT_EQ(decoder.offset(), static_cast<std::int64_t>(stream.size()));
  return all;
}

std::string decode_error(const std::string& stream) {
  try {
    Aedat4StreamDecoder decoder("test stream");
    decoder.push(std::span(stream.data(), stream.size()));
    EventBuffer batch;
    while (decoder.next(batch)) {}
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Aedat4StreamDecoder, DvPacketsDecodeToTheFilesEventsWhateverThePieces) {
  const Recording& r = recording();
  ASSERT_EQ(r.events.size(), 117'667u);  // the recording's published count
  for (const std::size_t max_piece : {std::size_t{1} << 20, std::size_t{4096}, std::size_t{7}}) {
    EXPECT_EQ(decode_in_pieces(r.stream, static_cast<unsigned>(max_piece), max_piece), r.events) << max_piece;
  }
  Aedat4StreamDecoder decoder("test stream");
  decoder.push(std::span(r.stream.data(), r.stream.size()));
  EventBuffer batch;
  ASSERT_TRUE(decoder.next(batch));
  EXPECT_EQ(decoder.stream().resolution, cv::Size(346, 260));
  EXPECT_EQ(decoder.stream().type, "EVTS");
  EXPECT_EQ(decoder.compression(), Aedat4Compression::lz4);
}

TEST(Aedat4StreamDecoder, NothingBeforeAWholePacket) {
  const Recording& r = recording();
  Aedat4StreamDecoder decoder("test stream");
  EventBuffer batch{{1, 2, 3, 1}};
  const std::size_t header = 4 + [&] {
    std::uint32_t n = 0;
    std::memcpy(&n, r.stream.data(), 4);
    return n;
  }();
  decoder.push(std::span(r.stream.data(), header - 1));
  EXPECT_FALSE(decoder.read_header());
  EXPECT_FALSE(decoder.next(batch));
  decoder.push(std::span(r.stream.data() + header - 1, 21));
  EXPECT_TRUE(decoder.read_header());
  EXPECT_EQ(decoder.pending_bytes(), 20u);
  EXPECT_FALSE(decoder.next(batch));
  EXPECT_TRUE(batch.empty());
  EXPECT_TRUE(decoder.has_header());
  EXPECT_EQ(decoder.pending_bytes(), 20u);
  EXPECT_EQ(decoder.offset(), static_cast<std::int64_t>(header));
}

TEST(Aedat4StreamDecoder, DamageNamesTheStreamAndByte) {
  const Recording& r = recording();
  const std::string header = network_header(Aedat4Compression::lz4, stream_xml("EVTS", 346, 260));
  // A file sent as it is: its version line is not a header size.
  EXPECT_NE(decode_error(test::read_text(davis)).find("test stream: byte 0: not a DV network stream"),
            std::string::npos);
  // A frame stream is not an event stream.
  EXPECT_NE(decode_error(network_header(Aedat4Compression::lz4, stream_xml("FRME", 346, 260)) + r.imu_packet)
                .find("not events (EVTS)"),
            std::string::npos);
  // A packet of a stream the header does not declare.
  EXPECT_NE(
      decode_error(header + r.imu_packet).find("byte " + std::to_string(header.size()) + ": a packet of stream 2"),
      std::string::npos)
      << decode_error(header + r.imu_packet);
  // A flipped byte inside the first packet's LZ4 frame.
  std::string flipped = r.stream;
  flipped[header.size() + 8 + 40] ^= 0x5a;
  EXPECT_NE(decode_error(flipped).find("byte " + std::to_string(header.size()) + ": damaged packet"), std::string::npos)
      << decode_error(flipped);
  // A negative body size.
  std::string bad_size = header + std::string("\0\0\0\0\xff\xff\xff\xff", 8);
  EXPECT_NE(decode_error(bad_size).find("body size -1"), std::string::npos);
  // Events outside a smaller sensor than the recording's.
  std::string small =
      network_header(Aedat4Compression::lz4, stream_xml("EVTS", 100, 100)) + r.stream.substr(header.size());
  EXPECT_NE(decode_error(small).find("outside the 100x100 sensor"), std::string::npos);
}

/// A one-connection server on a loopback socket that sends `bytes` in pieces, then closes.
class Server {
public:
  Server(std::string bytes, bool unix_socket, std::size_t max_piece = 30'000, bool hold_open = false)
      : bytes_(std::move(bytes)), max_piece_(max_piece) {
    // A UNIX socket's path is short (108 bytes): the temp folder's name fits.
    if (unix_socket) {
      path_ = dir_ / "dv.sock";
      listen_ = ::socket(AF_UNIX, SOCK_STREAM, 0);
      sockaddr_un a{};
      a.sun_family = AF_UNIX;
      EXPECT_LT(path_.string().size(), sizeof a.sun_path) << "set TMPDIR to a shorter folder";
      std::strncpy(a.sun_path, path_.c_str(), sizeof a.sun_path - 1);
      EXPECT_EQ(::bind(listen_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
      address_ = "unix:" + path_.string();
    } else {
      listen_ = ::socket(AF_INET, SOCK_STREAM, 0);
      sockaddr_in a{};
      a.sin_family = AF_INET;
      a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      EXPECT_EQ(::bind(listen_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
      socklen_t n = sizeof a;
      ::getsockname(listen_, reinterpret_cast<sockaddr*>(&a), &n);
      address_ = "tcp:127.0.0.1:" + std::to_string(ntohs(a.sin_port));
    }
    EXPECT_EQ(::listen(listen_, 1), 0);
    thread_ = std::thread([this, hold_open] {
      const int c = ::accept(listen_, nullptr, nullptr);
      if (c < 0) return;
      std::mt19937 rng(3);
      for (std::size_t at = 0; at < bytes_.size() && !stop_;) {
        const std::size_t n = std::min<std::size_t>(bytes_.size() - at, 1 + rng() % max_piece_);
        if (::send(c, bytes_.data() + at, n, MSG_NOSIGNAL) <= 0) break;
        at += n;
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
      while (hold_open && !stop_) std::this_thread::sleep_for(std::chrono::milliseconds(5));
      ::close(c);
    });
  }
  ~Server() {
    stop_ = true;
    ::shutdown(listen_, SHUT_RDWR);
    thread_.join();
    ::close(listen_);
  }
  const std::string& address() const { return address_; }

private:
  std::string bytes_, address_;
  std::size_t max_piece_;
  test::TempDir dir_;
  std::filesystem::path path_;
  int listen_ = -1;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

EventBuffer receive_all(Aedat4NetworkSource& source) {
  EventBuffer all, batch;
  while (source.read_for(batch, std::chrono::milliseconds(50))) all.insert(all.end(), batch.begin(), batch.end());
  return all;
}

TEST(Aedat4NetworkSource, ReceivesTheRecordingOverTcpAndUnixSockets) {
  const Recording& r = recording();
  const auto check = [&](const Server& server) {
    Aedat4NetworkSource source(server.address());
    EXPECT_EQ(source.stream().resolution, cv::Size(346, 260)) << server.address();
    EXPECT_EQ(receive_all(source), r.events) << server.address();
    EventBuffer batch{{1, 2, 3, 1}};
    EXPECT_FALSE(source.read_for(batch, std::chrono::milliseconds(0)));  // ended
    EXPECT_TRUE(batch.empty());
  };
  check(Server(r.stream, false));
  check(Server(r.stream, true));
  check(Server(r.stream, false, r.stream.size()));  // the header and the packets in one read
}

TEST(Aedat4NetworkSource, AStreamCutInsideAPacketIsAnError) {
  const Recording& r = recording();
  Server server(r.stream.substr(0, r.stream.size() - 100), false);
  Aedat4NetworkSource source(server.address());
  try {
    receive_all(source);
    FAIL() << "a cut stream read to its end";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(server.address() + ": byte "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("ended inside a packet"), std::string::npos) << e.what();
  }
}

TEST(Aedat4NetworkSource, AddressesAndRefusedConnections) {
  EXPECT_TRUE(Aedat4NetworkSource::is_address("tcp:localhost:7777"));
  EXPECT_TRUE(Aedat4NetworkSource::is_address("unix:/tmp/dv.sock"));
  EXPECT_FALSE(Aedat4NetworkSource::is_address("flight/events.aedat4"));
  for (const char* bad : {"tcp:localhost", "tcp::7777", "tcp:host:0", "tcp:host:65536", "tcp:host:77x", "unix:"}) {
    EXPECT_THROW(Aedat4NetworkSource{bad}, ConfigError) << bad;
  }
  // Nothing listens there: refused until the timeout, then one error naming the address.
  const test::TempDir dir;
  Aedat4NetworkSource source("unix:" + (dir / "nobody.sock").string(), {.connect_timeout_s = 0.3});
  try {
    source.connect();
    FAIL() << "connected to nothing";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nobody.sock: cannot connect"), std::string::npos) << e.what();
  }
}

TEST(Aedat4NetworkSource, ReadsNeverBlockLongerThanAsked) {
  // Nothing listens: each read returns within its timeout while it keeps trying, and the
  // connect timeout ends it with one error. A read that waited for the connection would take
  // the whole second; the bound leaves a loaded machine 40 times the 10 ms asked.
  const test::TempDir dir;
  Aedat4NetworkSource source("unix:" + (dir / "late.sock").string(), {.connect_timeout_s = 1.0});
  EventBuffer batch;
  const auto start = std::chrono::steady_clock::now();
  int reads = 0;
  try {
    for (;; ++reads) {
      const auto before = std::chrono::steady_clock::now();
      EXPECT_TRUE(source.read_for(batch, std::chrono::milliseconds(10)));
      EXPECT_LT(std::chrono::steady_clock::now() - before, std::chrono::milliseconds(400));
      EXPECT_TRUE(batch.empty());
    }
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot connect"), std::string::npos) << e.what();
  }
  EXPECT_GT(reads, 10);
  EXPECT_GE(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(1000));
}

TEST(Aedat4NetworkSource, AWrongSensorOrASilentServerIsAnError) {
  const Recording& r = recording();
  {
    Server server(r.stream, false);
    Aedat4NetworkSource source(server.address(), {.resolution = {640, 480}});
    try {
      source.connect();
      FAIL() << "a 346x260 stream taken for a 640x480 camera";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("the stream's sensor is 346x260, the camera's 640x480"), std::string::npos)
          << e.what();
    }
  }
  // The header, then nothing, the connection still open.
  const std::string header = r.stream.substr(0, r.stream.size() - 1).substr(0, [&] {
    std::uint32_t n = 0;
    std::memcpy(&n, r.stream.data(), 4);
    return 4 + n;
  }());
  Server server(header, false, header.size(), true);
  Aedat4NetworkSource source(server.address(), {.stall_timeout_s = 0.3});
  try {
    receive_all(source);
    FAIL() << "a silent server went unnoticed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the camera or its server stopped"), std::string::npos) << e.what();
  }
}

TEST(Aedat4Reader, DavisFramesFitTheirStreamAndTableEntries) {
  Aedat4Reader reader(davis);
  const Aedat4Stream* frames = nullptr;
  for (const Aedat4Stream& s : reader.streams()) {
    if (s.type == "FRME") frames = &s;
  }
  ASSERT_NE(frames, nullptr);
  std::vector<const Aedat4Packet*> entries;
  for (const Aedat4Packet& p : reader.packets()) {
    if (p.stream_id == frames->id) entries.push_back(&p);
  }
  ASSERT_FALSE(entries.empty());
  Aedat4Frame frame;
  std::size_t n = 0;
  while (reader.read_frame(frame)) {
    ASSERT_LT(n, entries.size());
    // DV's data table gives each frame packet's time: the frame's own.
    EXPECT_EQ(frame.t, entries[n]->t_start) << n;
    EXPECT_EQ(frame.image.size(), frames->resolution) << n;
    EXPECT_LE(frame.exposure_begin_t, frame.exposure_end_t) << n;
    double lo = 0, hi = 0;
    cv::minMaxLoc(frame.image.reshape(1), &lo, &hi);
    EXPECT_LT(lo, hi) << "a flat frame: the pixels were not read";
    ++n;
  }
  EXPECT_EQ(n, entries.size());
}

}  // namespace
}  // namespace evalt
