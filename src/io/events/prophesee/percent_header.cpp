#include "percent_header.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>

#include "evalt/core/error.hpp"

namespace evalt::prophesee {

namespace {

bool same_text_ignoring_case(std::string_view a, std::string_view b) noexcept {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           const auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; };
           return lower(x) == lower(y);
         });
}

std::string_view trimmed(std::string_view s) noexcept {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

}  // namespace

const PercentHeader::Field* PercentHeader::find(std::string_view key) const noexcept {
  for (const Field& f : fields)
    if (same_text_ignoring_case(f.key, key)) return &f;
  return nullptr;
}

std::string parse_percent_header(std::span<const std::uint8_t> bytes, bool whole_file, PercentHeader& header,
                                 std::int64_t& error_offset) {
  header = {};
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  std::size_t pos = 0;
  while (pos + 1 < text.size() && text[pos] == '%' && text[pos + 1] == ' ') {
    const std::size_t newline = text.find('\n', pos);
    if (newline == std::string_view::npos) {
      error_offset = static_cast<std::int64_t>(pos);
      if (whole_file) return "the file ends inside a header line (truncated file?)";
      return "header line longer than " + std::to_string(max_header_bytes / 1024) + " KiB or cut";
    }
    const std::string_view line = trimmed(text.substr(pos + 2, newline - pos - 2));
    const std::size_t space = line.find(' ');
    PercentHeader::Field field{std::string(line.substr(0, space)),
                               std::string(space == std::string_view::npos ? "" : trimmed(line.substr(space + 1))),
                               static_cast<std::int64_t>(pos)};
    pos = newline + 1;
    if (field.key == "end" && field.value.empty()) break;
    header.fields.push_back(std::move(field));
  }
  header.size = static_cast<std::int64_t>(pos);
  return {};
}

void read_at(std::FILE* file, std::int64_t offset, std::uint8_t* buffer, std::size_t size, const std::string& name) {
  if (std::fseek(file, static_cast<long>(offset), SEEK_SET) != 0 || std::fread(buffer, 1, size, file) != size)
    throw InputError(name, InputError::Unit::byte, offset, std::string("cannot read: ") + std::strerror(errno));
}

PercentHeader read_percent_header(std::FILE* file, std::int64_t file_size, const std::string& name) {
  const std::size_t n = static_cast<std::size_t>(std::min<std::int64_t>(file_size, max_header_bytes));
  std::vector<std::uint8_t> bytes(n);
  read_at(file, 0, bytes.data(), n, name);
  PercentHeader header;
  std::int64_t at = 0;
  const std::string error = parse_percent_header(bytes, n == static_cast<std::size_t>(file_size), header, at);
  if (!error.empty()) throw InputError(name, InputError::Unit::byte, at, error);
  return header;
}

int parse_pixels(std::string_view text) noexcept {
  int v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v < 1 || v > 65535) return -1;
  return v;
}

void check_reader_config(const char* reader, std::size_t batch_size, std::int64_t reorder_tolerance_us,
                         cv::Size resolution) {
  const std::string name(reader);
  if (batch_size < 1) throw ConfigError(name + ": batch_size must be >= 1");
  if (reorder_tolerance_us < 0) throw ConfigError(name + ": reorder_tolerance_us must be >= 0");
  const cv::Size r = resolution;
  if (r != cv::Size(0, 0) && (r.width < 1 || r.height < 1 || r.width > 65535 || r.height > 65535))
    throw ConfigError(name + ": resolution must be 1 .. 65535 pixels each way, or 0x0 for the header's");
}

}  // namespace evalt::prophesee
