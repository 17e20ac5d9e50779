// What every command shares: its messages on stderr and its checks of option values.
#include <cstdio>
#include <iostream>
#include <string>
#include <string_view>

#include <unistd.h>

#include "commands.hpp"
#include "evalt/core/error.hpp"

namespace {

/// Length of the valid UTF-8 sequence at `text[i]` that encodes a printable character (1 for
/// printable ASCII), or 0.
std::size_t printable_at(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char c = byte(i);
  if (c >= 0x20 && c < 0x7f) return 1;
  const std::size_t n = c >= 0xc2 && c <= 0xdf ? 2 : c >= 0xe0 && c <= 0xef ? 3 : c >= 0xf0 && c <= 0xf4 ? 4 : 0;
  if (n == 0 || i + n > text.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xc0) != 0x80) return 0;
  }
  return n;
}

}  // namespace

std::string evalt::app::one_line(std::string_view text) {
  constexpr std::size_t longest = 1000;  // a binary "line" echoed whole could be megabytes
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    if (out.size() >= longest) {
      out += " [...]";
      break;
    }
    if (const std::size_t n = printable_at(text, i); n > 0) {
      out.append(text.substr(i, n));
      i += n;
      continue;
    }
    char code[8];
    std::snprintf(code, sizeof code, "\\x%02x", static_cast<unsigned char>(text[i]));
    out += code;
    ++i;
  }
  return out;
}

bool evalt::app::stderr_is_terminal() { return isatty(fileno(stderr)) != 0; }

void evalt::app::warn(const std::string& file, const std::string& message) {
  std::cerr << "evalt: warning: " << one_line(file + ": " + message) << '\n';
}

void evalt::app::check_range(const char* option, double value, double lo, double hi) {
  if (value >= lo && value <= hi) return;
  char text[160];
  std::snprintf(text, sizeof text, "%s must be in [%g, %g], got %g", option, lo, hi, value);
  throw evalt::ConfigError(text);
}

std::string evalt::app::option_list(const CLI::App& app) {
  std::string out;
  for (const CLI::App* command : app.get_subcommands([](const CLI::App*) { return true; })) {
    for (const CLI::Option* option : command->get_options()) {
      if (option == command->get_help_ptr()) continue;
      const auto& long_names = option->get_lnames();
      const auto& short_names = option->get_snames();
      const std::string name = !long_names.empty()    ? "--" + long_names.front()
                               : !short_names.empty() ? "-" + short_names.front()
                                                      : "<" + option->get_name(true) + ">";
      out += command->get_name() + " " + name + "\n";
    }
  }
  return out;
}
