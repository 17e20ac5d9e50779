#pragma once
// The ULog reader's field types and declarations (`type[n] name`) and the values of
// information and parameter messages: what reading a format and a key takes, apart from the
// reader's walk through the file (src/io/logs/ulog.cpp).

#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "evalt/io/logs/ulog.hpp"

namespace evalt::ulog_detail {

constexpr std::uint32_t max_format_bytes = 65535;  // a data message's payload cannot hold more

/// A primitive type of the format, by the name formats give it.
struct Primitive {
  std::string_view name;
  UlogType type;
  std::uint32_t size;
};
/// The primitive named `name`; nullptr for a nested format's name.
const Primitive* primitive(std::string_view name);
/// Bytes of a primitive type.
std::uint32_t size_of(UlogType t);

template <class T>
T load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);  // little-endian hosts only, as every board we target
  return v;
}

/// `type[n] name` or `type name`, as the format and key strings write a field.
struct FieldDecl {
  std::string_view type;
  std::uint32_t array = 0;  // 0: a scalar
  std::string_view name;
};

/// `allow_empty_array`: keys of information messages may say `char[0]` for text of any length
/// (PX4 writes its multi-information this way).
std::optional<FieldDecl> parse_field(std::string_view text, bool allow_empty_array = false);

/// Decodes the value of an 'I', 'M', 'P' or 'Q' message; nullopt when it does not fit its key.
std::optional<UlogValue> decode_value(std::string_view key, std::span<const std::uint8_t> bytes);

}  // namespace evalt::ulog_detail
