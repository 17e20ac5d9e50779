#pragma once
/// @file
/// A MAVLink link over UDP, as autopilots and their simulators offer it (PX4 SITL listens on
/// 14540 for an onboard computer). POSIX sockets; Linux and macOS.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <span>
#include <string>

namespace evalt::mavlink {

/// `udp:HOST:PORT`: datagrams go to HOST:PORT (an IPv4 address or a name) from an ephemeral
/// local port, which the other side answers to; datagrams from anywhere are received.
/// `udpin:PORT`: listen on PORT; the peer is the first address whose datagram holds a MAVLink
/// frame with a good checksum from the autopilot (system `autopilot_system`, component
/// MAV_COMP_ID_AUTOPILOT1: PX4's and ArduPilot's own), and stays it. Until then nothing is
/// received or sent; after it, datagrams from any other address are ignored and counted, a
/// valid frame among them too (a ground station, a second vehicle, or a forged sender must not
/// take the estimates or feed the sensors). `send` and `receive` may run on two threads at once.
class UdpLink {
public:
  /// Opens the socket; throws `ConfigError` on a malformed address, `InputError` when the
  /// host is unknown or the socket cannot be opened or bound.
  explicit UdpLink(const std::string& address, std::uint8_t autopilot_system = 1);
  ~UdpLink();
  UdpLink(const UdpLink&) = delete;
  UdpLink& operator=(const UdpLink&) = delete;

  /// Sends one datagram; false (and counted) when it could not go (no peer yet, a full
  /// buffer, an ICMP refusal): a link to an autopilot must not stop the estimator.
  bool send(std::span<const std::uint8_t> bytes) noexcept;
  /// Waits at most `timeout` (in whole milliseconds, rounded down) for a datagram and copies it
  /// into `buffer`; 0 when none came.
  /// For `udpin:`, 0 also for a datagram ignored (not from the peer, and adopting none).
  std::size_t receive(std::span<std::uint8_t> buffer, std::chrono::microseconds timeout) noexcept;

  std::uint64_t send_failures() const noexcept { return send_failures_; }
  /// `udpin:`: datagrams ignored because they came from another address than the peer (or,
  /// before one, held no frame of the autopilot), and the good MAVLink frames they held.
  std::uint64_t ignored_datagrams() const noexcept { return ignored_datagrams_; }
  std::uint64_t ignored_frames() const noexcept { return ignored_frames_; }
  /// `udpin:`: true once a peer is adopted.
  bool has_peer() const noexcept;
  const std::string& address() const noexcept { return address_; }
  /// The local port (for `udp:`, the ephemeral one).
  int local_port() const noexcept { return local_port_; }

private:
  std::string address_;
  mutable std::mutex peer_mutex_;  // `udpin:` learns its peer on receive while another thread may send
  int fd_ = -1;
  int local_port_ = 0;
  bool have_peer_ = false;
  bool listening_ = false;
  alignas(8) unsigned char peer_[128] = {};  // sockaddr_storage, kept opaque here
  unsigned peer_length_ = 0;
  std::uint64_t send_failures_ = 0;
  std::uint64_t ignored_datagrams_ = 0, ignored_frames_ = 0;
  std::uint8_t autopilot_system_ = 1;
};

}  // namespace evalt::mavlink
