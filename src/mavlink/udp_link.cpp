#include "evalt/mavlink/udp_link.hpp"

#include <cerrno>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include "evalt/core/error.hpp"
#include "evalt/core/host_port.hpp"
#include "evalt/mavlink/frame.hpp"
#include "evalt/mavlink/messages.hpp"

namespace evalt::mavlink {
namespace {

int port_of(std::string_view text, const std::string& address) {
  const std::optional<int> port = parse_port(text);
  if (!port) throw ConfigError("mavlink address '" + address + "': the port must be 1..65535");
  return *port;
}

/// The good frames in `datagram`, and whether one is the autopilot's (`system`, component 1).
std::pair<std::uint64_t, bool> frames_in(std::span<const std::uint8_t> datagram, std::uint8_t system) {
  FrameParser parser(crc_extra_of);
  std::uint64_t frames = 0;
  bool autopilot = false;
  const auto on_frame = [&](const Frame& f) {
    ++frames;
    autopilot = autopilot || (f.header.system_id == system && f.header.component_id == values::comp_id_autopilot);
  };
  parser.push(datagram, on_frame);
  parser.finish(on_frame);
  return {frames, autopilot};
}

bool same_address(const sockaddr_storage& a, const unsigned char* b) {
  const auto& x = reinterpret_cast<const sockaddr_in&>(a);
  const auto& y = *reinterpret_cast<const sockaddr_in*>(b);
  return x.sin_family == y.sin_family && x.sin_port == y.sin_port && x.sin_addr.s_addr == y.sin_addr.s_addr;
}

}  // namespace

UdpLink::UdpLink(const std::string& address, std::uint8_t autopilot_system)
    : address_(address), autopilot_system_(autopilot_system) {
  static_assert(sizeof(peer_) >= sizeof(sockaddr_storage));
  std::string host;
  int port = 0;
  if (address.rfind("udpin:", 0) == 0) {
    listening_ = true;
    port = port_of(std::string_view(address).substr(6), address);
  } else if (address.rfind("udp:", 0) == 0) {
    const std::string_view rest = std::string_view(address).substr(4);
    const auto colon = rest.rfind(':');
    if (colon == std::string_view::npos || colon == 0)
      throw ConfigError("mavlink address '" + address + "': give udp:HOST:PORT or udpin:PORT");
    host = std::string(rest.substr(0, colon));
    port = port_of(rest.substr(colon + 1), address);
  } else {
    throw ConfigError("mavlink address '" + address + "': give udp:HOST:PORT or udpin:PORT");
  }
  fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd_ < 0) throw InputError(address, std::string("cannot open a UDP socket: ") + std::strerror(errno));
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_addr.s_addr = htonl(INADDR_ANY);
  local.sin_port = htons(static_cast<std::uint16_t>(listening_ ? port : 0));
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw InputError(address, "cannot bind the UDP socket: " + why);
  }
  socklen_t length = sizeof local;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &length);
  local_port_ = ntohs(local.sin_port);
  if (!listening_) {
    addrinfo hints{};
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_DGRAM;
    addrinfo* found = nullptr;
    if (::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found) != 0 || found == nullptr) {
      ::close(fd_);
      throw InputError(address, "unknown host '" + host + "'");
    }
    std::memcpy(peer_, found->ai_addr, found->ai_addrlen);
    peer_length_ = static_cast<unsigned>(found->ai_addrlen);
    have_peer_ = true;
    ::freeaddrinfo(found);
  }
}

UdpLink::~UdpLink() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpLink::send(std::span<const std::uint8_t> bytes) noexcept {
  const std::lock_guard lock(peer_mutex_);
  if (!have_peer_) {
    ++send_failures_;
    return false;
  }
  const ssize_t sent = ::sendto(fd_, bytes.data(), bytes.size(), MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(peer_),
                                static_cast<socklen_t>(peer_length_));
  if (sent != static_cast<ssize_t>(bytes.size())) {
    ++send_failures_;
    return false;
  }
  return true;
}

std::size_t UdpLink::receive(std::span<std::uint8_t> buffer, std::chrono::microseconds timeout) noexcept {
  pollfd p{fd_, POLLIN, 0};
  // Rounded down: a caller pacing itself to the microsecond loops over the last millisecond.
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(timeout);
  if (::poll(&p, 1, static_cast<int>(std::max<std::int64_t>(0, ms.count()))) <= 0) return 0;
  sockaddr_storage from{};
  socklen_t from_length = sizeof from;
  const ssize_t n =
      ::recvfrom(fd_, buffer.data(), buffer.size(), MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &from_length);
  if (n <= 0) return 0;
  if (listening_) {
    const std::lock_guard lock(peer_mutex_);
    if (have_peer_ && same_address(from, peer_)) return static_cast<std::size_t>(n);
    // Parsed only for a stranger: the peer's datagrams go to the caller's own parser.
    const auto [frames, autopilot] = frames_in(buffer.first(static_cast<std::size_t>(n)), autopilot_system_);
    if (have_peer_ || !autopilot || from.ss_family != AF_INET) {
      ++ignored_datagrams_;
      ignored_frames_ += frames;
      return 0;
    }
    std::memcpy(peer_, &from, from_length);
    peer_length_ = from_length;
    have_peer_ = true;
  }
  return static_cast<std::size_t>(n);
}

bool UdpLink::has_peer() const noexcept {
  const std::lock_guard lock(peer_mutex_);
  return have_peer_;
}

}  // namespace evalt::mavlink
