#pragma once
/// @file
/// Events from a camera over the network, as iniVation's DV software streams them (its
/// "Network TCP server" output, dv-processing's `NetworkWriter`), over TCP or a UNIX socket.
///
/// The stream is an AEDAT 4.0 file without the version line and without the data table: on
/// connecting, the server sends the IOHeader (a 4-byte little-endian size, then the flatbuffer
/// "IOHE": compression, data-table position -1, the XML description of its one stream), then
/// packets as a file holds them (int32 stream id, int32 body size, a body that is one LZ4 or
/// ZSTD frame, or raw bytes, of a size-prefixed "EVTS" flatbuffer). The client sends nothing:
/// DV closes a connection that sends it data.

#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "evalt/core/event.hpp"
#include "evalt/core/event_source.hpp"
#include "evalt/io/events/aedat4.hpp"

namespace evalt {
namespace aedat4 {
class Decompressor;
}

/// Aedat4StreamDecoder's parameters.
struct Aedat4StreamDecoderConfig {
  /// Event timestamps may go back by at most this much (then clamped); more is an error.
  std::int64_t reorder_tolerance_us = 1000;
  /// A body, or what it decompresses to, larger than this is damage (DV's packets are at most
  /// a few MiB).
  std::size_t max_packet_bytes = 32u << 20;
};

/// Turns the bytes of a DV network stream, in pieces of any size, into batches of events (one
/// batch per packet), in constant memory: buffers of about two packets at most.
///
/// Damage is an `InputError` naming the stream and the byte offset (from the start of the
/// stream): a header that is not an IOHeader or declares no event stream, a packet of another
/// stream or one that does not decompress, fails flatbuffer verification, holds an event
/// outside the sensor or a timestamp that goes back.
class Aedat4StreamDecoder final {
public:
  using Config = Aedat4StreamDecoderConfig;

  /// `name` names the stream in errors (its address).
  explicit Aedat4StreamDecoder(std::string name, Config config = {});
  ~Aedat4StreamDecoder();
  Aedat4StreamDecoder(Aedat4StreamDecoder&&) noexcept;
  Aedat4StreamDecoder& operator=(Aedat4StreamDecoder&&) noexcept;

  /// Takes the next bytes of the stream.
  void push(std::span<const char> bytes);
  /// Replaces `batch` with the events of the next whole packet buffered; false, with `batch`
  /// empty, when none is whole yet.
  bool next(EventBuffer& batch);

  /// Reads the IOHeader when it is whole (throws when it is damaged); true once it has been
  /// read. `next` reads it too.
  bool read_header();
  /// True once the IOHeader has been read (then `stream()` and `compression()` hold).
  bool has_header() const noexcept;
  const Aedat4Stream& stream() const;
  Aedat4Compression compression() const noexcept;
  /// Bytes taken that do not make a whole packet (or header) yet: at the end of the stream,
  /// more than 0 means it was cut.
  std::size_t pending_bytes() const noexcept;
  /// Bytes of the stream decoded so far (header and whole packets).
  std::int64_t offset() const noexcept;

private:
  struct State;
  std::unique_ptr<State> state_;
};

/// Aedat4NetworkSource's parameters.
struct Aedat4NetworkSourceConfig {
  Aedat4StreamDecoderConfig decoder = {};
  /// For the connection and the header: a refused connection (a camera node still starting)
  /// is tried again every 100 ms until then.
  double connect_timeout_s = 10;
  /// No byte for this long once streaming is an error: the camera or its server stopped.
  double stall_timeout_s = 5;
  /// The sensor the stream must declare (the camera file's); 0 x 0: any.
  cv::Size resolution{0, 0};
};

/// A DV network stream's events as an `EventSource` that a live run reads without blocking.
/// `address` is `tcp:HOST:PORT` (a name, an IPv4 or an IPv6 address without brackets; every
/// address a name resolves to is tried) or `unix:PATH`. It connects without blocking, a step
/// per read (`read_for` waits at most its timeout, connecting or not), or at once by
/// `connect()`; errors name the address.
class Aedat4NetworkSource final : public RealTimeEventSource {
public:
  using Config = Aedat4NetworkSourceConfig;

  explicit Aedat4NetworkSource(std::string address, Config config = {});
  ~Aedat4NetworkSource() override;
  Aedat4NetworkSource(const Aedat4NetworkSource&) = delete;
  Aedat4NetworkSource& operator=(const Aedat4NetworkSource&) = delete;

  /// Connects and reads the IOHeader, waiting up to `connect_timeout_s`; throws `InputError`
  /// naming the address.
  void connect();
  /// The stream the server declared (connects first when needed).
  const Aedat4Stream& stream();
  const std::string& address() const noexcept { return address_; }

  bool read(EventBuffer& batch) override;
  bool read_for(EventBuffer& batch, std::chrono::microseconds timeout) override;
  std::string name() const override { return address_; }

  /// True when `text` names a network stream rather than a file (`tcp:` or `unix:`).
  static bool is_address(const std::string& text) noexcept;

private:
  struct Endpoint;
  /// At most `timeout_ms` of work towards the connection and the header; true once the header
  /// has been read.
  bool advance(int timeout_ms);
  /// Opens the next endpoint's socket and starts connecting; false (and closed) when refused.
  bool start_connecting();
  void close_socket() noexcept;
  [[noreturn]] void fail(const std::string& message);
  /// Waits at most `timeout_ms` for bytes and takes them; false at the end of the stream.
  bool receive(int timeout_ms);

  std::string address_;
  Config config_;
  Aedat4StreamDecoder decoder_;
  std::vector<Endpoint> endpoints_;
  std::size_t next_endpoint_ = 0;
  int fd_ = -1;
  bool started_ = false, connecting_ = false, ended_ = false;
  int last_error_ = 0;
  std::chrono::steady_clock::time_point deadline_, retry_at_, last_bytes_;
  std::vector<char> chunk_;
};

}  // namespace evalt
