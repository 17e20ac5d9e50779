#include "io/bags/ros1_records.hpp"

#include <algorithm>

#include "evalt/core/error.hpp"

namespace evalt::ros1 {

void RecordFields::parse(std::span<const std::uint8_t> bytes, const std::string& source, std::int64_t offset) {
  fields_.clear();
  source_ = &source;
  offset_ = offset;
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    if (bytes.size() - pos < 4)
      throw InputError(
          source, InputError::Unit::byte, offset,
          "record header ends inside a field length (" + std::to_string(bytes.size() - pos) + " bytes left)");
    const std::uint32_t length = load_u32(bytes.data() + pos);
    pos += 4;
    if (length > bytes.size() - pos)
      throw InputError(source, InputError::Unit::byte, offset,
                       "record header field of " + std::to_string(length) + " bytes runs past the header (" +
                           std::to_string(bytes.size() - pos) + " bytes left)");
    const auto field = bytes.subspan(pos, length);
    pos += length;
    const auto eq = std::find(field.begin(), field.end(), std::uint8_t{'='});
    if (eq == field.end())
      throw InputError(source, InputError::Unit::byte, offset, "record header field without '=': not a bag record");
    const auto name_size = static_cast<std::size_t>(eq - field.begin());
    fields_.push_back(
        {std::string_view(reinterpret_cast<const char*>(field.data()), name_size), field.subspan(name_size + 1)});
  }
}

std::span<const std::uint8_t> RecordFields::find(std::string_view name) const noexcept {
  for (const Field& f : fields_)
    if (f.name == name) return f.value;
  return {};
}

std::span<const std::uint8_t> RecordFields::fixed(std::string_view name, std::size_t size) const {
  for (const Field& f : fields_) {
    if (f.name != name) continue;
    if (f.value.size() != size)
      throw InputError(*source_, InputError::Unit::byte, offset_,
                       "record field '" + std::string(name) + "' holds " + std::to_string(f.value.size()) +
                           " bytes, expected " + std::to_string(size));
    return f.value;
  }
  throw InputError(*source_, InputError::Unit::byte, offset_, "record has no '" + std::string(name) + "' field");
}

std::string_view RecordFields::text(std::string_view name) const {
  for (const Field& f : fields_)
    if (f.name == name) return {reinterpret_cast<const char*>(f.value.data()), f.value.size()};
  throw InputError(*source_, InputError::Unit::byte, offset_, "record has no '" + std::string(name) + "' field");
}

bool split_record(std::span<const std::uint8_t> bytes, std::size_t pos, RecordSpan& record, std::string& cut) {
  const std::size_t left = bytes.size() - pos;
  if (left < 4) {
    cut = "record header length cut (" + std::to_string(left) + " bytes left)";
    return false;
  }
  const std::uint32_t header_size = load_u32(bytes.data() + pos);
  if (header_size > left - 4 || left - 4 - header_size < 4) {
    cut = "record header of " + std::to_string(header_size) + " bytes runs past the end (" + std::to_string(left) +
          " bytes left)";
    return false;
  }
  const std::uint32_t data_size = load_u32(bytes.data() + pos + 4 + header_size);
  if (data_size > left - 8 - header_size) {
    cut = "record data of " + std::to_string(data_size) + " bytes runs past the end (" +
          std::to_string(left - 8 - header_size) + " bytes left)";
    return false;
  }
  record.header = bytes.subspan(pos + 4, header_size);
  record.data = bytes.subspan(pos + 8 + header_size, data_size);
  record.size = std::size_t{8} + header_size + data_size;
  return true;
}

}  // namespace evalt::ros1
