#pragma once
/// @file
/// The `HOST:PORT` part of the addresses that the CLI takes (`udp:HOST:PORT`, `tcp:HOST:PORT`).

#include <optional>
#include <string>
#include <string_view>

namespace evalt {

/// A port written as one to five decimal digits, 1..65535 (no sign, no spaces); none otherwise.
std::optional<int> parse_port(std::string_view text) noexcept;

struct HostPort {
  std::string host;
  int port = 0;
};

/// `HOST:PORT` split at its last colon, so that a numeric IPv6 host keeps its own (`::1:5760`);
/// none without a colon, with an empty host, or without a valid port.
std::optional<HostPort> split_host_port(std::string_view text);

}  // namespace evalt
