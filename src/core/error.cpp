#include "evalt/core/error.hpp"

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
}  // namespace

InputError::InputError(std::string source, std::string message)
    : InputError(std::move(source), Unit::none, -1, std::move(message)) {}

InputError::InputError(std::string source, Unit unit, std::int64_t position, std::string message)
    : Error(format(source, unit, position, message)),
      source_(std::move(source)),
      unit_(unit),
      position_(position),
      message_(std::move(message)) {}

}  // namespace evalt
