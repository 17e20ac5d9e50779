#pragma once
/// @file
/// Names of enum values as files and the command line spell them, one table per enum, so
/// that the value -> name and name -> value directions cannot drift apart.

#include <cstddef>
#include <string>
#include <string_view>

#include "evalt/core/error.hpp"

namespace evalt {

/// One row of an enum's name table.
template <class Enum>
struct EnumName {
  Enum value;
  std::string_view name;
};

/// The name of `value` in `table`; "?" for a value the table lacks.
template <class Enum, std::size_t N>
constexpr std::string_view enum_name(const EnumName<Enum> (&table)[N], Enum value) noexcept {
  for (const EnumName<Enum>& row : table) {
    if (row.value == value) return row.name;
  }
  return "?";
}

/// The names of `table`, comma separated, in table order.
template <class Enum, std::size_t N>
std::string enum_names(const EnumName<Enum> (&table)[N]) {
  std::string out;
  for (const EnumName<Enum>& row : table) {
    if (!out.empty()) out += ", ";
    out += row.name;
  }
  return out;
}

/// The value named `name`. Throws `ConfigError` reading "unknown <what> '<name>' (<names>)".
template <class Enum, std::size_t N>
Enum parse_enum(const EnumName<Enum> (&table)[N], std::string_view name, std::string_view what) {
  for (const EnumName<Enum>& row : table) {
    if (row.name == name) return row.value;
  }
  throw ConfigError("unknown " + std::string(what) + " '" + std::string(name) + "' (" + enum_names(table) + ")");
}

}  // namespace evalt
