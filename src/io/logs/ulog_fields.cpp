// The ULog reader's field types, field declarations and message values (ulog_fields.hpp), and
// the public reads of a data message's fields.
#include "io/logs/ulog_fields.hpp"

#include <algorithm>
#include <charconv>
#include <limits>
#include <system_error>

namespace evalt {
namespace ulog_detail {

namespace {
constexpr Primitive primitives[] = {
    {"int8_t", UlogType::int8, 1},     {"uint8_t", UlogType::uint8, 1},   {"int16_t", UlogType::int16, 2},
    {"uint16_t", UlogType::uint16, 2}, {"int32_t", UlogType::int32, 4},   {"uint32_t", UlogType::uint32, 4},
    {"int64_t", UlogType::int64, 8},   {"uint64_t", UlogType::uint64, 8}, {"float", UlogType::float32, 4},
    {"double", UlogType::float64, 8},  {"bool", UlogType::boolean, 1},    {"char", UlogType::character, 1},
};
}  // namespace

const Primitive* primitive(std::string_view name) {
  for (const Primitive& p : primitives) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

std::uint32_t size_of(UlogType t) {
  for (const Primitive& p : primitives) {
    if (p.type == t) return p.size;
  }
  return 1;
}

std::optional<FieldDecl> parse_field(std::string_view text, bool allow_empty_array) {
  const auto space = text.find(' ');
  if (space == std::string_view::npos || space == 0 || space + 1 >= text.size()) return std::nullopt;
  FieldDecl f;
  f.type = text.substr(0, space);
  f.name = text.substr(space + 1);
  if (f.name.find_first_of(" [];:") != std::string_view::npos) return std::nullopt;
  if (const auto open = f.type.find('['); open != std::string_view::npos) {
    if (f.type.back() != ']' || open == 0) return std::nullopt;
    const std::string_view digits = f.type.substr(open + 1, f.type.size() - open - 2);
    std::uint32_t n = 0;
    const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), n);
    if (digits.empty() || r.ec != std::errc() || r.ptr != digits.data() + digits.size() ||
        (n == 0 && !allow_empty_array) || n > max_format_bytes) {
      return std::nullopt;
    }
    f.array = std::max<std::uint32_t>(n, 1);
    f.type = f.type.substr(0, open);
  }
  return f;
}

namespace {

std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return {buf, r.ptr};
}

}  // namespace

std::optional<UlogValue> decode_value(std::string_view key, std::span<const std::uint8_t> bytes) {
  const auto decl = parse_field(key, true);
  if (!decl) return std::nullopt;
  UlogValue v;
  v.name = std::string(decl->name);
  v.type = std::string(key.substr(0, key.size() - decl->name.size() - 1));
  const Primitive* p = primitive(decl->type);
  if (p != nullptr && p->type == UlogType::character && decl->array > 0) {
    v.text.assign(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    if (const auto nul = v.text.find('\0'); nul != std::string::npos) v.text.resize(nul);
    return v;
  }
  if (p == nullptr || decl->array > 0) return v;  // a custom or array type: kept by name only
  if (bytes.size() != p->size) return std::nullopt;
  const UlogField f{v.name, p->type, 0, 1};
  const double x = ulog_number(bytes, f);
  v.number = x;
  switch (p->type) {
    case UlogType::int64:
      v.text = std::to_string(load<std::int64_t>(bytes.data()));
      break;
    case UlogType::uint64:
      v.text = std::to_string(load<std::uint64_t>(bytes.data()));
      break;
    case UlogType::float32:
    case UlogType::float64:
      v.text = shortest(x);
      break;
    default:
      v.text = std::to_string(static_cast<std::int64_t>(x));
      break;
  }
  return v;
}

}  // namespace ulog_detail

using ulog_detail::load;
using ulog_detail::size_of;

const UlogField* UlogFormat::find(std::string_view field_name) const noexcept {
  for (const UlogField& f : fields) {
    if (f.name == field_name) return &f;
  }
  return nullptr;
}

double ulog_number(std::span<const std::uint8_t> payload, const UlogField& field, std::uint32_t index) {
  const std::uint32_t size = size_of(field.type);
  const std::uint64_t at = std::uint64_t{field.offset} + std::uint64_t{index} * size;
  if (index >= field.count || at + size > payload.size()) return std::numeric_limits<double>::quiet_NaN();
  const std::uint8_t* p = payload.data() + at;
  switch (field.type) {
    case UlogType::int8:
      return load<std::int8_t>(p);
    case UlogType::uint8:
      return load<std::uint8_t>(p);
    case UlogType::int16:
      return load<std::int16_t>(p);
    case UlogType::uint16:
      return load<std::uint16_t>(p);
    case UlogType::int32:
      return load<std::int32_t>(p);
    case UlogType::uint32:
      return load<std::uint32_t>(p);
    case UlogType::int64:
      return static_cast<double>(load<std::int64_t>(p));
    case UlogType::uint64:
      return static_cast<double>(load<std::uint64_t>(p));
    case UlogType::float32:
      return load<float>(p);
    case UlogType::float64:
      return load<double>(p);
    case UlogType::boolean:
      return *p != 0 ? 1.0 : 0.0;
    case UlogType::character:
      return static_cast<double>(*p);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace evalt
