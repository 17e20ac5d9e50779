#include "evalt/io/text/headered_csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "evalt/core/error.hpp"
#include "io/text/text_input.hpp"

namespace evalt {

HeaderedCsvReader::HeaderedCsvReader(const std::filesystem::path& path, std::span<const std::string_view> required,
                                     std::span<const std::string_view> optional)
    : lines_(std::make_unique<io_detail::LineSource>(path)) {
  std::string_view line;
  bool have_header = false;
  while (lines_->next(line)) {
    if (lines_->line_number() == 1 && line.starts_with("\xEF\xBB\xBF")) line.remove_prefix(3);  // UTF-8 BOM
    if (io_detail::is_blank_or_comment(line)) continue;
    have_header = true;
    break;
  }
  std::string expected;
  for (const auto name : required) {
    if (!expected.empty()) expected += ',';
    expected += name;
  }
  if (!have_header) throw InputError(lines_->name(), "empty file: expected a header '" + expected + "'");
  std::vector<std::string_view> names;
  io_detail::split_commas(line, names);
  header_width_ = names.size();
  const auto find = [&](std::string_view name) {
    const auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? absent : static_cast<std::size_t>(it - names.begin());
  };
  for (const auto name : required) {
    const std::size_t index = find(name);
    if (index == absent) lines_->fail("header lacks column '" + std::string(name) + "' (expected '" + expected + "')");
    required_.push_back(index);
    required_names_.emplace_back(name);
  }
  for (const auto name : optional) {
    optional_.push_back(find(name));
    optional_names_.emplace_back(name);
  }
}

HeaderedCsvReader::~HeaderedCsvReader() = default;
HeaderedCsvReader::HeaderedCsvReader(HeaderedCsvReader&&) noexcept = default;
HeaderedCsvReader& HeaderedCsvReader::operator=(HeaderedCsvReader&&) noexcept = default;

bool HeaderedCsvReader::next() {
  std::string_view line;
  while (lines_->next(line)) {
    if (io_detail::is_blank_or_comment(line)) continue;
    io_detail::split_commas(line, fields_);
    if (fields_.size() < header_width_) {
      lines_->fail("row has " + std::to_string(fields_.size()) + " columns, the header " +
                   std::to_string(header_width_));
    }
    return true;
  }
  return false;
}

std::int64_t HeaderedCsvReader::time_us(std::size_t i) {
  const std::string_view field = fields_[required_[i]];
  std::int64_t t = 0;
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), t);
  if (ec != std::errc{} || end != field.data() + field.size() || field.empty()) {
    lines_->fail("bad timestamp '" + std::string(field) + "': expected integer microseconds");
  }
  if (t < last_t_) {
    lines_->fail("timestamp " + std::to_string(t) + " goes back in time (previous " + std::to_string(last_t_) + ")");
  }
  last_t_ = t;
  return t;
}

double HeaderedCsvReader::number(std::size_t i) {
  const auto value = number_or_empty(i);
  if (!value) lines_->fail("empty value in column '" + required_names_[i] + "'");
  return *value;
}

std::optional<double> HeaderedCsvReader::number_or_empty(std::size_t i) {
  return parse_number(fields_[required_[i]], required_names_[i]);
}

std::optional<double> HeaderedCsvReader::optional_number(std::size_t i) {
  if (optional_[i] == absent) return std::nullopt;
  return parse_number(fields_[optional_[i]], optional_names_[i]);
}

std::string_view HeaderedCsvReader::optional_text(std::size_t i) const {
  return optional_[i] == absent ? std::string_view{} : fields_[optional_[i]];
}

void HeaderedCsvReader::fail(const std::string& message) const { lines_->fail(message); }

const std::string& HeaderedCsvReader::name() const noexcept { return lines_->name(); }

std::optional<double> HeaderedCsvReader::parse_number(std::string_view field, std::string_view column) const {
  if (field.empty()) return std::nullopt;
  if (field.front() == '+') field.remove_prefix(1);
  double value = 0;
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
  if (ec != std::errc{} || end != field.data() + field.size() || !std::isfinite(value)) {
    lines_->fail("bad value '" + std::string(field) + "' in column '" + std::string(column) +
                 "': expected a finite number");
  }
  return value;
}

}  // namespace evalt
