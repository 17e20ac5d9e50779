// What every command shares: its messages on stderr and its checks of option values.
#include <cstdio>
#include <iostream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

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

/// The decimal integer `text` as CLI11 should read it ("" and its canonical digits), or why it is
/// none: CLI11 2.1's strtoull wraps "-1" to 2^64 - 1, strtoll saturates past 2^63, "010" is octal.
std::pair<std::string, std::string> decimal_integer(std::string_view text, bool is_signed) {
  const std::string range = is_signed ? "-9223372036854775808 .. 9223372036854775807" : "0 .. 18446744073709551615";
  const auto bad = [&](const char* what) {
    return std::pair(std::string(what) + " '" + evalt::app::one_line(text) + "': give a decimal whole number in " + range,
                     std::string());
  };
  std::string_view digits = text;
  const bool negative = !digits.empty() && digits.front() == '-';
  if (!digits.empty() && (digits.front() == '-' || digits.front() == '+')) digits.remove_prefix(1);
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string_view::npos) return bad("not a number");
  while (digits.size() > 1 && digits.front() == '0') digits.remove_prefix(1);
  if (digits == "0") return {"", "0"};
  if (negative && !is_signed) return bad("out of range");
  // Compared as digit strings of equal length: no arithmetic that could itself overflow.
  const std::string_view top = is_signed ? (negative ? "9223372036854775808" : "9223372036854775807")
                                         : "18446744073709551615";
  if (digits.size() > top.size() || (digits.size() == top.size() && digits > top)) return bad("out of range");
  return {"", (negative ? "-" : "") + std::string(digits)};
}

}  // namespace

void evalt::app::check_integer_options(CLI::App& app) {
  std::vector<CLI::App*> commands = app.get_subcommands([](const CLI::App*) { return true; });
  commands.push_back(&app);
  for (CLI::App* command : commands) {
    for (CLI::Option* option : command->get_options()) {
      const std::string type = option->get_type_name();
      if (type != "INT" && type != "UINT") continue;
      // A transform: the canonical digits replace the text, so "010" is ten, not octal eight.
      const auto check = [is_signed = type == "INT"](std::string& text) {
        auto [why, canonical] = decimal_integer(text, is_signed);
        if (why.empty()) text = canonical;
        return why;
      };
      option->transform(CLI::Validator(check, ""));
    }
  }
}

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
      if (option == command->get_help_ptr() || option->get_group().empty()) continue;  // hidden: not a user's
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
