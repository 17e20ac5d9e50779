#include "evalt/io/events/aedat4_stream.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>

#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "compression.hpp"
#include "evalt/core/error.hpp"
#include "evalt/core/host_port.hpp"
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
      const std::string_view raw(at() + 8, static_cast<std::size_t>(size));
      const fb::EventPacket* packet = nullptr;
      try {
        std::string_view bytes;
        if (compression == Aedat4Compression::none) {
          body.assign(raw.begin(), raw.end());  // in the stream it may be misaligned
          bytes = {body.data(), body.size()};
        } else {
          bytes = decompressor.run(compression, raw, config.max_packet_bytes);
        }
        packet = aedat4::verified_root<fb::EventPacket>(bytes, "EVTS");
      } catch (const aedat4::CodecError& e) {
        fail(packet_at, std::string("damaged packet: ") + e.what());
      }
      consume(8 + static_cast<std::size_t>(size));  // `packet` lies in `body` or the decompressor's buffer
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

// Complete before the constructor: clang instantiates the vector's members there.
struct Aedat4NetworkSource::Endpoint {
  sockaddr_storage address{};
  socklen_t length = 0;
};

bool Aedat4NetworkSource::is_address(const std::string& text) noexcept {
  return text.rfind("tcp:", 0) == 0 || text.rfind("unix:", 0) == 0;
}

Aedat4NetworkSource::Aedat4NetworkSource(std::string address, Config config)
    : address_(std::move(address)), config_(config), decoder_(address_, config.decoder) {
  if (!is_address(address_)) throw ConfigError("event stream '" + address_ + "': give tcp:HOST:PORT or unix:PATH");
  if (!(config_.connect_timeout_s > 0 && config_.connect_timeout_s <= 3600))
    throw ConfigError("event stream: the connect timeout must be in (0, 3600] s");
  if (!(config_.stall_timeout_s > 0 && config_.stall_timeout_s <= 3600))
    throw ConfigError("event stream: the stall timeout must be in (0, 3600] s");
  if (address_.rfind("tcp:", 0) == 0) {
    if (!split_host_port(std::string_view(address_).substr(4)))
      throw ConfigError("event stream '" + address_ + "': give tcp:HOST:PORT with a port 1..65535");
  } else if (address_.size() <= 5 || address_.size() - 5 >= sizeof(sockaddr_un::sun_path)) {
    throw ConfigError("event stream '" + address_ + "': a UNIX socket path of 1.." +
                      std::to_string(sizeof(sockaddr_un::sun_path) - 1) + " bytes");
  }
}

Aedat4NetworkSource::~Aedat4NetworkSource() { close_socket(); }

void Aedat4NetworkSource::close_socket() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  connecting_ = false;
}

void Aedat4NetworkSource::fail(const std::string& message) {
  close_socket();
  throw InputError(address_, message);
}

bool Aedat4NetworkSource::start_connecting() {
  const Endpoint& e = endpoints_[next_endpoint_];
  next_endpoint_ = (next_endpoint_ + 1) % endpoints_.size();
  fd_ = ::socket(e.address.ss_family, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) fail(std::string("cannot open a socket: ") + std::strerror(errno));
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&e.address), e.length) == 0) return true;
  last_error_ = errno;
  if (last_error_ == EINPROGRESS) {
    connecting_ = true;
    return true;
  }
  close_socket();
  return false;
}

bool Aedat4NetworkSource::advance(int timeout_ms) {
  using clock = std::chrono::steady_clock;
  if (decoder_.has_header()) return true;
  if (!started_) {
    started_ = true;
    deadline_ = clock::now() +
                std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(config_.connect_timeout_s));
    if (address_.rfind("unix:", 0) == 0) {
      Endpoint e;
      auto& where = reinterpret_cast<sockaddr_un&>(e.address);
      where.sun_family = AF_UNIX;
      std::memcpy(where.sun_path, address_.c_str() + 5, address_.size() - 5);
      e.length = sizeof(sockaddr_un);
      endpoints_.push_back(e);
    } else {
      const HostPort to = *split_host_port(std::string_view(address_).substr(4));  // checked when made
      addrinfo hints{};
      hints.ai_family = AF_UNSPEC;
      hints.ai_socktype = SOCK_STREAM;
      addrinfo* found = nullptr;
      if (const int rc = ::getaddrinfo(to.host.c_str(), std::to_string(to.port).c_str(), &hints, &found); rc != 0)
        fail("cannot resolve '" + to.host + "': " + ::gai_strerror(rc));
      for (const addrinfo* a = found; a != nullptr; a = a->ai_next) {
        if (a->ai_addrlen > sizeof(sockaddr_storage)) continue;
        Endpoint e;
        std::memcpy(&e.address, a->ai_addr, a->ai_addrlen);
        e.length = a->ai_addrlen;
        endpoints_.push_back(e);
      }
      ::freeaddrinfo(found);
      if (endpoints_.empty()) fail("cannot resolve '" + to.host + "': no address");
    }
  }
  const auto now = clock::now();
  if (now >= deadline_) {
    if (fd_ >= 0 && !connecting_) fail("connected, but no stream header came");
    fail("cannot connect: " + std::string(std::strerror(last_error_ != 0 ? last_error_ : ETIMEDOUT)));
  }
  const int left_ms = static_cast<int>(std::chrono::ceil<std::chrono::milliseconds>(deadline_ - now).count());
  timeout_ms = std::clamp(timeout_ms, 0, left_ms);
  if (fd_ < 0) {
    if (now < retry_at_) {
      std::this_thread::sleep_for(std::min<clock::duration>(retry_at_ - now, std::chrono::milliseconds(timeout_ms)));
      return false;
    }
    if (!start_connecting()) {
      // Nobody listens there (yet): a camera node still starting. Anything else is final.
      const int e = last_error_;
      if (e != ECONNREFUSED && e != ENOENT && e != ENETUNREACH && e != EHOSTUNREACH && e != ECONNRESET)
        fail(std::string("cannot connect: ") + std::strerror(e));
      if (next_endpoint_ == 0) retry_at_ = now + std::chrono::milliseconds(100);
      return false;
    }
  }
  if (connecting_) {
    pollfd p{fd_, POLLOUT, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return false;
    int error = 0;
    socklen_t length = sizeof error;
    ::getsockopt(fd_, SOL_SOCKET, SO_ERROR, &error, &length);
    connecting_ = false;
    if (error != 0) {
      last_error_ = error;
      close_socket();
      if (next_endpoint_ == 0) retry_at_ = clock::now() + std::chrono::milliseconds(100);
      return false;
    }
    timeout_ms = 0;  // spent on connecting
  }
  chunk_.resize(1u << 20);
  if (!receive(timeout_ms)) fail("the server closed the stream before its header");
  if (!decoder_.read_header()) return false;
  const cv::Size declared = decoder_.stream().resolution, wanted = config_.resolution;
  if (wanted.area() > 0 && declared != wanted) {
    fail("the stream's sensor is " + std::to_string(declared.width) + "x" + std::to_string(declared.height) +
         ", the camera's " + std::to_string(wanted.width) + "x" + std::to_string(wanted.height));
  }
  last_bytes_ = clock::now();
  return true;
}

void Aedat4NetworkSource::connect() {
  while (!advance(100)) {}
}

const Aedat4Stream& Aedat4NetworkSource::stream() {
  connect();
  return decoder_.stream();
}

bool Aedat4NetworkSource::receive(int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, timeout_ms);
  if (ready < 0 && errno != EINTR) fail(std::string("cannot read: ") + std::strerror(errno));
  if (ready <= 0) return true;
  const ssize_t n = ::recv(fd_, chunk_.data(), chunk_.size(), 0);
  if (n < 0) {
    if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) return true;
    fail(std::string("cannot read: ") + std::strerror(errno));
  }
  if (n == 0) {
    if (decoder_.pending_bytes() > 0) {
      const std::size_t pending = decoder_.pending_bytes();
      close_socket();
      throw InputError(address_, InputError::Unit::byte, decoder_.offset(),
                       "the stream ended inside a packet (" + std::to_string(pending) + " bytes of it came)");
    }
    return false;
  }
  last_bytes_ = std::chrono::steady_clock::now();
  decoder_.push(std::span(chunk_).first(static_cast<std::size_t>(n)));
  return true;
}

bool Aedat4NetworkSource::read_for(EventBuffer& batch, std::chrono::microseconds timeout) {
  batch.clear();
  const int ms = static_cast<int>(std::clamp<std::int64_t>((timeout.count() + 999) / 1000, 0, 1'000'000));
  if (!decoder_.has_header() && !advance(ms)) return true;
  if (decoder_.next(batch)) return true;
  if (ended_) return false;
  if (!receive(ms)) {
    ended_ = true;
    close_socket();
    return false;
  }
  if (decoder_.next(batch)) return true;
  const double quiet_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_bytes_).count();
  if (quiet_s > config_.stall_timeout_s) {
    char text[64];
    std::snprintf(text, sizeof text, "no data for %.1f s: the camera or its server stopped", quiet_s);
    fail(text);
  }
  return true;
}

bool Aedat4NetworkSource::read(EventBuffer& batch) {
  for (;;) {
    if (!read_for(batch, std::chrono::milliseconds(100))) return false;
    if (!batch.empty()) return true;
  }
}

}  // namespace evalt
