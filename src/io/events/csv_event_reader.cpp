#include "evalt/io/events/csv_event_reader.hpp"

#include <algorithm>
#include <limits>
#include <optional>
#include <utility>

#include "evalt/core/error.hpp"
#include "io/text/text_input.hpp"

namespace evalt {

using io_detail::FieldCursor;
using io_detail::LineSource;

struct CsvEventReader::State {
  LineSource lines;
  Config config;
  Layout layout = Layout::csv_microseconds;
  std::optional<std::string_view> pending_first_row;  // a TXT file's first line is data
  std::string first_row_storage;
  std::int64_t latest_t = std::numeric_limits<std::int64_t>::min();
  std::int64_t events_read = 0;
  std::int64_t events_reordered = 0;

  State(LineSource source, Config cfg) : lines(std::move(source)), config(cfg) {
    if (config.batch_size == 0) throw ConfigError("CsvEventReader: batch_size must be >= 1, got 0");
    if (config.reorder_tolerance_us < 0) {
      throw ConfigError("CsvEventReader: reorder_tolerance_us must be >= 0, got " +
                        std::to_string(config.reorder_tolerance_us));
    }
    if (config.resolution.width < 0 || config.resolution.height < 0 || config.resolution.width > 65536 ||
        config.resolution.height > 65536) {
      throw ConfigError("CsvEventReader: resolution out of range: " + std::to_string(config.resolution.width) + "x" +
                        std::to_string(config.resolution.height));
    }
    detect_layout();
  }

  void detect_layout() {
    std::string_view line;
    while (lines.next(line)) {
      if (lines.line_number() == 1 && line.starts_with("\xEF\xBB\xBF")) line.remove_prefix(3);  // UTF-8 BOM
      if (io_detail::is_blank_or_comment(line)) continue;
      FieldCursor c(line);
      c.skip_blanks();
      const char first = c.at_end() ? '\0' : *c.p;
      const bool numeric = (first >= '0' && first <= '9') || first == '.' || first == '+' || first == '-';
      if (!numeric) {
        check_header(line);
        layout = Layout::csv_microseconds;
        return;
      }
      if (line.find(',') != std::string_view::npos) {
        lines.fail("missing header: a comma-separated event file must start with the header 't,x,y,p'");
      }
      layout = Layout::txt_seconds;
      first_row_storage.assign(line);
      pending_first_row = first_row_storage;
      return;
    }
    // Empty file, or only comments: a valid stream of zero events.
  }

  void check_header(std::string_view line) {
    std::vector<std::string_view> names;
    io_detail::split_commas(line, names);
    static constexpr std::string_view short_names[] = {"t", "x", "y", "p"};
    static constexpr std::string_view long_names[] = {"timestamp", "x", "y", "polarity"};
    for (std::size_t i = 0; i < 4; ++i) {
      if (i >= names.size() || (names[i] != short_names[i] && names[i] != long_names[i])) {
        lines.fail("bad header '" + std::string(line) + "': expected the first columns to be 't,x,y,p'");
      }
    }
  }

  /// The common case, a well-formed row (`digits,digits,digits,0|1[,...]` in CSV,
  /// `seconds x y 0|1` separated by single blanks in TXT) with pixels in range and time in
  /// order, in one pass without the general parser's checks. Anything else returns false and
  /// goes through `parse_row`, which finds and reports the problem.
  template <bool csv>
  bool parse_plain_row(std::string_view line, Event& e) noexcept {
    const char* p = line.data();
    const char* const end = p + line.size();
    auto field = [&](std::int64_t& v, std::ptrdiff_t max_digits) {
      const char* start = p;
      // Unsigned, so that the digits of an over-long field (rejected below) wrap instead of
      // overflowing: no branch added to the loop.
      std::uint64_t u = 0;
      while (p != end && static_cast<unsigned>(*p - '0') < 10u) u = u * 10 + static_cast<unsigned>(*p++ - '0');
      v = static_cast<std::int64_t>(u);
      return p != start && p - start <= max_digits && p != end && *p++ == (csv ? ',' : ' ');
    };
    std::int64_t t, x, y;
    if constexpr (csv) {
      if (!field(t, 18)) return false;
    } else {
      FieldCursor c(line);
      if (!c.parse_seconds_as_us(t) || c.at_end() || *c.p != ' ') return false;
      p = c.p + 1;
    }
    if (!field(x, 5) || !field(y, 5)) return false;
    if (p == end || (*p != '0' && *p != '1')) return false;
    const int polarity = *p++ - '0';
    if (p != end && (!csv || *p != ',')) return false;
    const cv::Size res = config.resolution;
    if (x > 65535 || y > 65535 || (res.width > 0 && (x >= res.width || y >= res.height))) return false;
    if (t < latest_t) return false;
    latest_t = t;
    e.t = t;
    e.x = static_cast<std::uint16_t>(x);
    e.y = static_cast<std::uint16_t>(y);
    e.polarity = static_cast<std::uint8_t>(polarity);
    return true;
  }

  void parse_row(std::string_view line, Event& e) {
    FieldCursor c(line);
    c.skip_blanks();
    const bool csv = layout == Layout::csv_microseconds;
    std::int64_t t = 0;
    if (csv ? !c.parse_int(t) : !c.parse_seconds_as_us(t)) {
      lines.fail(csv ? "bad timestamp: expected integer microseconds" : "bad timestamp: expected seconds");
    }
    if (t < 0) lines.fail("negative timestamp " + std::to_string(t));
    auto field_ended = [&] { return c.at_end() || *c.p == ',' || *c.p == ' ' || *c.p == '\t'; };
    auto next_field = [&](const char* what) {
      if (csv) {
        if (!c.expect(',')) lines.fail(std::string("missing column '") + what + "'");
      } else {
        c.skip_blanks();
        if (c.at_end()) lines.fail(std::string("missing column '") + what + "'");
      }
    };
    if (!field_ended()) lines.fail("bad timestamp: unexpected character '" + std::string(1, *c.p) + "'");
    int x = 0, y = 0, p = 0;
    next_field("x");
    if (!c.parse_int(x) || !field_ended()) lines.fail("bad x: expected an integer pixel column");
    next_field("y");
    if (!c.parse_int(y) || !field_ended()) lines.fail("bad y: expected an integer pixel row");
    next_field("p");
    if (!c.parse_int(p) || !field_ended()) lines.fail("bad polarity: expected 0, 1 or -1");
    c.skip_blanks();
    if (!c.at_end() && !(csv && *c.p == ',')) {
      lines.fail(std::string("unexpected text after the polarity: '") + std::string(c.p, c.end) + "'");
    }
    if (x < 0 || y < 0 || x > 65535 || y > 65535) {
      lines.fail("pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") is out of range");
    }
    const cv::Size res = config.resolution;
    if (res.width > 0 && (x >= res.width || y >= res.height)) {
      lines.fail("pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") is outside the declared " +
                 std::to_string(res.width) + "x" + std::to_string(res.height) + " resolution");
    }
    if (p != 0 && p != 1 && p != -1) lines.fail("bad polarity " + std::to_string(p) + ": expected 0, 1 or -1");
    if (t < latest_t) {
      if (time_behind(latest_t, t) > static_cast<std::uint64_t>(config.reorder_tolerance_us)) {
        lines.fail("timestamp " + std::to_string(t) + " us goes back " + std::to_string(time_behind(latest_t, t)) +
                   " us (tolerance " + std::to_string(config.reorder_tolerance_us) + " us)");
      }
      t = latest_t;
      ++events_reordered;
    }
    latest_t = t;
    e.t = t;
    e.x = static_cast<std::uint16_t>(x);
    e.y = static_cast<std::uint16_t>(y);
    e.polarity = p == 1 ? 1 : 0;
  }

  bool read(EventBuffer& batch) {
    batch.clear();
    batch.reserve(config.batch_size);
    Event e;
    if (pending_first_row) {
      parse_row(*pending_first_row, e);
      batch.push_back(e);
      pending_first_row.reset();
    }
    std::string_view line;
    while (batch.size() < config.batch_size && lines.next(line)) {
      if (layout == Layout::csv_microseconds ? parse_plain_row<true>(line, e) : parse_plain_row<false>(line, e)) {
        batch.push_back(e);
        continue;
      }
      if (io_detail::is_blank_or_comment(line)) continue;
      parse_row(line, e);
      batch.push_back(e);
    }
    events_read += static_cast<std::int64_t>(batch.size());
    return !batch.empty();
  }
};

CsvEventReader::CsvEventReader(const std::filesystem::path& path, Config config)
    : state_(std::make_unique<State>(LineSource(path), config)) {}

CsvEventReader CsvEventReader::from_text(std::string name, std::string contents, Config config) {
  return CsvEventReader(std::make_unique<State>(LineSource(std::move(name), std::move(contents)), config));
}

CsvEventReader::CsvEventReader(std::unique_ptr<State> state) : state_(std::move(state)) {}

CsvEventReader::~CsvEventReader() = default;
CsvEventReader::CsvEventReader(CsvEventReader&&) noexcept = default;
CsvEventReader& CsvEventReader::operator=(CsvEventReader&&) noexcept = default;

bool CsvEventReader::read(EventBuffer& batch) { return state_->read(batch); }
CsvEventReader::Layout CsvEventReader::layout() const noexcept { return state_->layout; }
std::int64_t CsvEventReader::events_read() const noexcept { return state_->events_read; }
std::int64_t CsvEventReader::events_reordered() const noexcept { return state_->events_reordered; }

}  // namespace evalt
