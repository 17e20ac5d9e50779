#include "evalt/core/error.hpp"

#include <cstdio>
#include <utility>

namespace evalt {
namespace {
std::string format(const std::string& source, InputError::Unit unit, std::int64_t position,
                   const std::string& message) {
  switch (unit) {
    case InputError::Unit::line:
      return source + ":" + std::to_string(position) + ": " + message;
    case InputError::Unit::byte:
      return source + ": byte " + std::to_string(position) + ": " + message;
    case InputError::Unit::none:
      break;
  }
  return source + ": " + message;
}

/// `what()` is a C string: a NUL byte echoed from a binary file would cut the message short.
std::string without_nul(std::string text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (c == '\0') {
      out += "\\x00";
    } else {
      out += c;
    }
  }
  return out;
}
}  // namespace

InputError::InputError(std::string source, std::int64_t line, std::int64_t column, std::string message)
    : Error(without_nul(source + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message)),
      source_(std::move(source)),
      unit_(Unit::line),
      position_(line),
      column_(column),
      message_(std::move(message)) {}

InputError::InputError(std::string source, std::string message)
    : InputError(std::move(source), Unit::none, -1, std::move(message)) {}

InputError::InputError(std::string source, Unit unit, std::int64_t position, std::string message)
    : Error(without_nul(format(source, unit, position, message))),
      source_(std::move(source)),
      unit_(unit),
      position_(position),
      message_(std::move(message)) {}

std::string number_text(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

}  // namespace evalt
