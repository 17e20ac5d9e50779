#include "evalt/core/host_port.hpp"

#include <algorithm>

namespace evalt {

std::optional<int> parse_port(std::string_view text) noexcept {
  if (text.empty() || text.size() > 5 ||
      !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return std::nullopt;
  int port = 0;
  for (const char c : text) port = 10 * port + (c - '0');
  if (port < 1 || port > 65535) return std::nullopt;
  return port;
}

std::optional<HostPort> split_host_port(std::string_view text) {
  const auto colon = text.rfind(':');
  if (colon == std::string_view::npos || colon == 0) return std::nullopt;
  const std::optional<int> port = parse_port(text.substr(colon + 1));
  if (!port) return std::nullopt;
  return HostPort{std::string(text.substr(0, colon)), *port};
}

}  // namespace evalt
