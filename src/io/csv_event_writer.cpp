#include "evalt/io/csv_event_writer.hpp"

#include <charconv>

namespace evalt {
namespace {
constexpr std::size_t flush_bytes = std::size_t{1} << 20;
constexpr std::size_t max_row_bytes = 48;  // 20 digits of t, two 5-digit coordinates, p, separators
}  // namespace

CsvEventWriter::CsvEventWriter(const std::filesystem::path& path) : file_(path) {
  buffer_.reserve(flush_bytes + max_row_bytes);
  buffer_ = "t,x,y,p\n";
}

void CsvEventWriter::write(EventView events) {
  char row[max_row_bytes];
  for (const Event& e : events) {
    // Fixed fields: t in [0, 20), x in [21, 26), y in [27, 32); separators after each.
    char* p = std::to_chars(row, row + 20, e.t).ptr;
    *p++ = ',';
    p = std::to_chars(p, p + 5, e.x).ptr;
    *p++ = ',';
    p = std::to_chars(p, p + 5, e.y).ptr;
    *p++ = ',';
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
