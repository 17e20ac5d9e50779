#include "evalt/io/events/csv_event_writer.hpp"

#include <charconv>

namespace evalt {
namespace {
constexpr std::size_t flush_bytes = std::size_t{1} << 20;
constexpr std::size_t max_row_bytes = 48;  // sign and 20 digits of t, a point, two 5-digit coordinates, p, separators

/// Seconds with six decimals, exactly the microseconds: no binary floating point on the way.
char* seconds(char* p, std::int64_t t_us) {
  std::uint64_t magnitude = t_us < 0 ? 0 - static_cast<std::uint64_t>(t_us) : static_cast<std::uint64_t>(t_us);
  if (t_us < 0) *p++ = '-';
  p = std::to_chars(p, p + 20, magnitude / 1'000'000).ptr;
  *p++ = '.';
  magnitude %= 1'000'000;
  for (int d = 5; d >= 0; --d) {
    p[d] = static_cast<char>('0' + magnitude % 10);
    magnitude /= 10;
  }
  return p + 6;
}
}  // namespace

CsvEventWriter::CsvEventWriter(const std::filesystem::path& path, EventTextLayout layout)
    : file_(path), layout_(layout) {
  buffer_.reserve(flush_bytes + max_row_bytes);
  if (layout_ == EventTextLayout::csv_microseconds) buffer_ = "t,x,y,p\n";
}

void CsvEventWriter::write(EventView events) {
  char row[max_row_bytes];
  const bool csv = layout_ == EventTextLayout::csv_microseconds;
  const char separator = csv ? ',' : ' ';
  for (const Event& e : events) {
    char* p = csv ? std::to_chars(row, row + 21, e.t).ptr : seconds(row, e.t);
    *p++ = separator;
    p = std::to_chars(p, p + 5, e.x).ptr;
    *p++ = separator;
    p = std::to_chars(p, p + 5, e.y).ptr;
    *p++ = separator;
    *p++ = e.polarity != 0 ? '1' : '0';
    *p++ = '\n';
    buffer_.append(row, p);
    if (buffer_.size() >= flush_bytes) flush();
  }
}

void CsvEventWriter::flush() {
  file_.write(buffer_);
  buffer_.clear();
}

void CsvEventWriter::close() {
  flush();
  file_.commit();
}

}  // namespace evalt
