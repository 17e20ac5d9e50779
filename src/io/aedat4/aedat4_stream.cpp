#include "evalt/io/aedat4_stream.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "compression.hpp"
#include "evalt/core/error.hpp"
#include "packet_decoding.hpp"
#include "stream_xml.hpp"

namespace evalt {
namespace fb = aedat4::fb;
namespace {

constexpr std::size_t max_header_bytes = 1u << 20;  // a stream's header is under a KiB

std::uint32_t read_u32(const char* p) {
  std::uint32_t v = 0;
  std::memcpy(&v, p, 4);
  return v;
}

}  // namespace

struct Aedat4StreamDecoder::State {
  std::string name;
  Config config;
  std::vector<char> buffer;  // bytes taken and not yet decoded, from `start`
  std::size_t start = 0;
  std::int64_t offset = 0;  // of buffer[start] in the stream
  bool has_header = false;
  Aedat4Stream stream;
  Aedat4Compression compression = Aedat4Compression::none;
  aedat4::EventCursor cursor;
  std::vector<char> body;  // a packet's body, copied so that its flatbuffer is aligned
  aedat4::Decompressor decompressor;

  [[noreturn]] void fail(std::int64_t at, const std::string& message) const {
    throw InputError(name, InputError::Unit::byte, at, message);
  }
  std::size_t available() const { return buffer.size() - start; }
  const char* at() const { return buffer.data() + start; }
  void consume(std::size_t n) {
    start += n;
    offset += static_cast<std::int64_t>(n);
    if (start == buffer.size()) {
      buffer.clear();
      start = 0;
    }
  }

  bool read_header() {
    if (available() < 4) return false;
    const std::uint32_t size = read_u32(at());
    if (size < 12 || size > max_header_bytes) {
      fail(offset, "not a DV network stream: an IOHeader of " + std::to_string(size) +
                       " bytes (a file's '#!AER-DAT4.0' line is not sent over the network)");
    }
    if (available() < 4 + static_cast<std::size_t>(size)) return false;
    body.assign(at(), at() + 4 + size);
    const auto* header = aedat4::verified_root<fb::IoHeader>({body.data(), body.size()}, "IOHE");
    if (header == nullptr) fail(offset, "damaged IOHeader (flatbuffer 'IOHE' fails verification)");
    const auto c = static_cast<std::int32_t>(header->compression());
    if (c < 0 || c > 4) fail(offset, "unknown compression type " + std::to_string(c));
    compression = static_cast<Aedat4Compression>(c);
    const auto streams = aedat4::parse_stream_xml(header->info_node() ? header->info_node()->string_view() : "");
    if (!streams) fail(offset, "the header's stream description is not readable XML");
    const auto events = std::find_if(streams->begin(), streams->end(), [](const auto& s) { return s.type == "EVTS"; });
    if (events == streams->end()) {
      fail(offset, streams->empty() ? "the header declares no stream"
                                    : "the stream is '" + streams->front().type + "', not events (EVTS)");
    }
    stream = *events;
    cursor.resolution = stream.resolution;
    cursor.reorder_tolerance_us = config.reorder_tolerance_us;
    has_header = true;
    consume(4 + size);
    return true;
  }

  bool next(EventBuffer& batch) {
    batch.clear();
    if (!has_header && !read_header()) return false;
    for (;;) {
      if (available() < 8) return false;
      std::int32_t id = 0, size = 0;
      std::memcpy(&id, at(), 4);
      std::memcpy(&size, at() + 4, 4);
      if (size < 0 || static_cast<std::size_t>(size) > config.max_packet_bytes)
        fail(offset, "damaged packet header: body size " + std::to_string(size));
      if (available() < 8 + static_cast<std::size_t>(size)) return false;
      const std::int64_t packet_at = offset;
      if (id != stream.id) {
        fail(packet_at, "a packet of stream " + std::to_string(id) + ", but the header declares only stream " +
                            std::to_string(stream.id));
      }
      body.assign(at() + 8, at() + 8 + size);
      consume(8 + static_cast<std::size_t>(size));
      const fb::EventPacket* packet = nullptr;
      try {
        const std::string_view bytes =
            decompressor.run(compression, {body.data(), body.size()}, config.max_packet_bytes);
        packet = aedat4::verified_root<fb::EventPacket>(bytes, "EVTS");
      } catch (const aedat4::CodecError& e) {
        fail(packet_at, std::string("damaged packet: ") + e.what());
      }
      if (packet == nullptr) fail(packet_at, "damaged packet: not a valid 'EVTS' flatbuffer");
      const auto* elements = packet->elements();
      if (elements == nullptr || elements->size() == 0) continue;
      if (reinterpret_cast<std::uintptr_t>(elements->data()) % alignof(fb::Event) != 0)
        fail(packet_at, "damaged packet: misaligned event vector");
      if (const std::string problem = aedat4::append_events(*elements, cursor, batch); !problem.empty())
        fail(packet_at, problem);
      return true;
    }
  }
};

Aedat4StreamDecoder::Aedat4StreamDecoder(std::string name, Config config) : state_(std::make_unique<State>()) {
  if (config.reorder_tolerance_us < 0) throw ConfigError("Aedat4StreamDecoder: reorder_tolerance_us must be >= 0");
  state_->name = std::move(name);
  state_->config = config;
}
Aedat4StreamDecoder::~Aedat4StreamDecoder() = default;
Aedat4StreamDecoder::Aedat4StreamDecoder(Aedat4StreamDecoder&&) noexcept = default;
Aedat4StreamDecoder& Aedat4StreamDecoder::operator=(Aedat4StreamDecoder&&) noexcept = default;

void Aedat4StreamDecoder::push(std::span<const char> bytes) {
  State& s = *state_;
  if (s.start > 0 && s.start >= s.buffer.size() / 2) {  // keep the buffer to about one packet
    s.buffer.erase(s.buffer.begin(), s.buffer.begin() + static_cast<std::ptrdiff_t>(s.start));
    s.start = 0;
  }
  s.buffer.insert(s.buffer.end(), bytes.begin(), bytes.end());
}

bool Aedat4StreamDecoder::next(EventBuffer& batch) { return state_->next(batch); }
bool Aedat4StreamDecoder::read_header() { return state_->has_header || state_->read_header(); }
bool Aedat4StreamDecoder::has_header() const noexcept { return state_->has_header; }
const Aedat4Stream& Aedat4StreamDecoder::stream() const {
  if (!state_->has_header) throw std::logic_error("Aedat4StreamDecoder::stream before the header");
  return state_->stream;
}
Aedat4Compression Aedat4StreamDecoder::compression() const noexcept { return state_->compression; }
std::size_t Aedat4StreamDecoder::pending_bytes() const noexcept { return state_->available(); }
std::int64_t Aedat4StreamDecoder::offset() const noexcept { return state_->offset; }

// ------------------------------------------------------------------------------------------

bool Aedat4NetworkSource::is_address(const std::string& text) noexcept {
  return text.rfind("tcp:", 0) == 0 || text.rfind("unix:", 0) == 0;
}

Aedat4NetworkSource::Aedat4NetworkSource(std::string address, Config config)
    : address_(std::move(address)), config_(config), decoder_(address_, config.decoder) {
  if (!is_address(address_)) throw ConfigError("event stream '" + address_ + "': give tcp:HOST:PORT or unix:PATH");
  if (!(config_.connect_timeout_s > 0 && config_.connect_timeout_s <= 3600))
    throw ConfigError("event stream: the connect timeout must be in (0, 3600] s");
  if (address_.rfind("tcp:", 0) == 0) {
    const std::string rest = address_.substr(4);
    const auto colon = rest.rfind(':');
    const std::string port = colon == std::string::npos ? "" : rest.substr(colon + 1);
    int value = 0;
    const bool digits = !port.empty() && port.size() <= 5 &&
                        std::all_of(port.begin(), port.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (digits) value = std::stoi(port);
    if (colon == std::string::npos || colon == 0 || !digits || value < 1 || value > 65535)
      throw ConfigError("event stream '" + address_ + "': give tcp:HOST:PORT with a port 1..65535");
  } else if (address_.size() <= 5 || address_.size() - 5 >= sizeof(sockaddr_un::sun_path)) {
    throw ConfigError("event stream '" + address_ + "': a UNIX socket path of 1.." +
                      std::to_string(sizeof(sockaddr_un::sun_path) - 1) + " bytes");
  }
}

Aedat4NetworkSource::~Aedat4NetworkSource() {
  if (fd_ >= 0) ::close(fd_);
}

void Aedat4NetworkSource::connect() {
  if (fd_ >= 0) return;
  using clock = std::chrono::steady_clock;
  const auto give_up = clock::now() + std::chrono::duration_cast<clock::duration>(
                                          std::chrono::duration<double>(config_.connect_timeout_s));
  int error = 0;
  for (;;) {
    if (address_.rfind("unix:", 0) == 0) {
      sockaddr_un where{};
      where.sun_family = AF_UNIX;
      std::memcpy(where.sun_path, address_.c_str() + 5, address_.size() - 5);
      fd_ = ::socket(AF_UNIX, SOCK_STREAM, 0);
      if (fd_ >= 0 && ::connect(fd_, reinterpret_cast<const sockaddr*>(&where), sizeof where) == 0) break;
      error = errno;
    } else {
      const std::string rest = address_.substr(4);
      const auto colon = rest.rfind(':');
      addrinfo hints{};
      hints.ai_family = AF_UNSPEC;
      hints.ai_socktype = SOCK_STREAM;
      addrinfo* found = nullptr;
      if (::getaddrinfo(rest.substr(0, colon).c_str(), rest.substr(colon + 1).c_str(), &hints, &found) != 0 ||
          found == nullptr) {
        throw InputError(address_, "unknown host '" + rest.substr(0, colon) + "'");
      }
      fd_ = ::socket(found->ai_family, SOCK_STREAM, 0);
      const bool connected = fd_ >= 0 && ::connect(fd_, found->ai_addr, found->ai_addrlen) == 0;
      error = errno;
      ::freeaddrinfo(found);
      if (connected) break;
    }
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    // A camera node that is still starting refuses; anything else will not get better.
    if (clock::now() >= give_up || (error != ECONNREFUSED && error != ENOENT))
      throw InputError(address_, std::string("cannot connect: ") + std::strerror(error));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  chunk_.resize(1u << 20);
  while (!decoder_.has_header()) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(give_up - clock::now()).count();
    if (left <= 0) throw InputError(address_, "connected, but no stream header came");
    if (!receive(static_cast<int>(left))) throw InputError(address_, "the server closed the stream before its header");
    decoder_.read_header();
  }
}

const Aedat4Stream& Aedat4NetworkSource::stream() {
  connect();
  return decoder_.stream();
}

bool Aedat4NetworkSource::receive(int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, timeout_ms);
  if (ready < 0 && errno != EINTR) throw InputError(address_, std::string("cannot read: ") + std::strerror(errno));
  if (ready <= 0) return true;
  const ssize_t n = ::recv(fd_, chunk_.data(), chunk_.size(), 0);
  if (n < 0) {
    if (errno == EINTR || errno == EAGAIN) return true;
    throw InputError(address_, std::string("cannot read: ") + std::strerror(errno));
  }
  if (n == 0) {
    if (decoder_.pending_bytes() > 0) {
      throw InputError(
          address_, InputError::Unit::byte, decoder_.offset(),
          "the stream ended inside a packet (" + std::to_string(decoder_.pending_bytes()) + " bytes of it came)");
    }
    return false;
  }
  decoder_.push(std::span(chunk_).first(static_cast<std::size_t>(n)));
  return true;
}

bool Aedat4NetworkSource::read_for(EventBuffer& batch, std::chrono::microseconds timeout) {
  connect();
  if (decoder_.next(batch)) return true;
  if (ended_) return false;
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(timeout).count();
  if (!receive(static_cast<int>(std::clamp<std::int64_t>(ms, 0, 1'000'000)))) {
    ended_ = true;
    return false;
  }
  decoder_.next(batch);
  return true;
}

bool Aedat4NetworkSource::read(EventBuffer& batch) {
  for (;;) {
    if (!read_for(batch, std::chrono::seconds(1))) return false;
    if (!batch.empty()) return true;
  }
}

}  // namespace evalt
