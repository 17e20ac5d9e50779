#include "evalt/io/events/csv_event_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>
#include <utility>

#include "evalt/core/error.hpp"
#include "io/ordered_work_queue.hpp"
#include "io/text/text_input.hpp"

namespace evalt {

using io_detail::FieldCursor;
using io_detail::LineSource;

namespace {

constexpr std::size_t piece_bytes = std::size_t{1} << 19;  // text parsed at once by one thread
// A line this long is an error: as `LineSource` finds it, when it fills its largest buffer.
constexpr std::size_t long_line_bytes = LineSource::max_line_bytes + LineSource::chunk_bytes;

/// Whole lines of the file, parsed ahead on a worker thread.
struct TextPiece {
  std::string text;
  std::size_t size = 0;  // of `text`, which is only ever grown
  EventBuffer events;    // when `plain`
  bool plain = false;    // every line a plain row (`parse_plain_row`), blank or a comment
  std::int64_t lines = 0;
  std::string error;  // raised at the line after the piece's ("read error")
};

struct FileCloser {
  void operator()(std::FILE* f) const noexcept { std::fclose(f); }
};

}  // namespace

struct CsvEventReader::State {
  LineSource lines;
  Config config;
  std::filesystem::path path;  // empty for text in memory
  Layout layout = Layout::csv_microseconds;
  std::optional<std::string_view> pending_first_row;  // a TXT file's first line is data
  std::string first_row_storage;
  std::int64_t latest_t = std::numeric_limits<std::int64_t>::min();
  std::int64_t events_read = 0;
  std::int64_t events_reordered = 0;
  std::int64_t error_line = -1;  // where `fail` points: -1 for `lines`' line
  // With io_threads > 1: pieces of the file parsed ahead, 2 per thread, taken in order.
  std::unique_ptr<std::FILE, FileCloser> ahead_file;
  bool ahead_file_done = false;
  std::string carry;  // the start of a line that the next piece begins with
  std::int64_t line_number = 0;
  std::vector<TextPiece> pieces;
  TextPiece* piece = nullptr;  // the one being handed out
  std::size_t piece_event = 0, piece_at = 0;
  std::unique_ptr<io_detail::OrderedWorkQueue> ahead;  // last: its threads stop first

  State(LineSource source, Config cfg, std::filesystem::path file = {})
      : lines(std::move(source)), config(cfg), path(std::move(file)) {
    io_detail::check_io_threads("CsvEventReader", config.io_threads);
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
  static bool parse_plain_row(std::string_view line, Event& e, std::int64_t& latest_t, cv::Size res) noexcept {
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
    if (x > 65535 || y > 65535 || (res.width > 0 && (x >= res.width || y >= res.height))) return false;
    if (t < latest_t) return false;
    latest_t = t;
    e.t = t;
    e.x = static_cast<std::uint16_t>(x);
    e.y = static_cast<std::uint16_t>(y);
    e.polarity = static_cast<std::uint8_t>(polarity);
    return true;
  }

  [[noreturn]] void fail(const std::string& message) const {
    if (error_line < 0) lines.fail(message);
    throw InputError(lines.name(), InputError::Unit::line, error_line, message);
  }

  bool parse_plain_row(std::string_view line, Event& e) noexcept {
    return layout == Layout::csv_microseconds ? parse_plain_row<true>(line, e, latest_t, config.resolution)
                                              : parse_plain_row<false>(line, e, latest_t, config.resolution);
  }

  void parse_row(std::string_view line, Event& e) {
    FieldCursor c(line);
    c.skip_blanks();
    const bool csv = layout == Layout::csv_microseconds;
    std::int64_t t = 0;
    if (csv ? !c.parse_int(t) : !c.parse_seconds_as_us(t)) {
      fail(csv ? "bad timestamp: expected integer microseconds" : "bad timestamp: expected seconds");
    }
    if (t < 0) fail("negative timestamp " + std::to_string(t));
    auto field_ended = [&] { return c.at_end() || *c.p == ',' || *c.p == ' ' || *c.p == '\t'; };
    auto next_field = [&](const char* what) {
      if (csv) {
        if (!c.expect(',')) fail(std::string("missing column '") + what + "'");
      } else {
        c.skip_blanks();
        if (c.at_end()) fail(std::string("missing column '") + what + "'");
      }
    };
    if (!field_ended()) fail("bad timestamp: unexpected character '" + std::string(1, *c.p) + "'");
    int x = 0, y = 0, p = 0;
    next_field("x");
    if (!c.parse_int(x) || !field_ended()) fail("bad x: expected an integer pixel column");
    next_field("y");
    if (!c.parse_int(y) || !field_ended()) fail("bad y: expected an integer pixel row");
    next_field("p");
    if (!c.parse_int(p) || !field_ended()) fail("bad polarity: expected 0, 1 or -1");
    c.skip_blanks();
    if (!c.at_end() && !(csv && *c.p == ',')) {
      fail(std::string("unexpected text after the polarity: '") + std::string(c.p, c.end) + "'");
    }
    if (x < 0 || y < 0 || x > 65535 || y > 65535) {
      fail("pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") is out of range");
    }
    const cv::Size res = config.resolution;
    if (res.width > 0 && (x >= res.width || y >= res.height)) {
      fail("pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") is outside the declared " +
           std::to_string(res.width) + "x" + std::to_string(res.height) + " resolution");
    }
    if (p != 0 && p != 1 && p != -1) fail("bad polarity " + std::to_string(p) + ": expected 0, 1 or -1");
    if (t < latest_t) {
      if (time_behind(latest_t, t) > static_cast<std::uint64_t>(config.reorder_tolerance_us)) {
        fail("timestamp " + std::to_string(t) + " us goes back " + std::to_string(time_behind(latest_t, t)) +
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
    if (ahead || (config.io_threads > 1 && !path.empty())) return read_ahead(batch);
    std::string_view line;
    while (batch.size() < config.batch_size && lines.next(line)) {
      if (parse_plain_row(line, e)) {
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

  // ---- io_threads > 1: the same rows, split into pieces of whole lines parsed on threads.
  // A piece whose rows are all plain and in order, and that starts no earlier than the rows
  // before it, is taken as the thread parsed it; any other is parsed again here, row by row,
  // so that clamping, line numbers and errors are exactly those of `read`.

  bool read_ahead(EventBuffer& batch) {
    if (!ahead) start_ahead();
    while (batch.size() < config.batch_size && (piece != nullptr || next_piece())) {
      if (!piece->plain) {
        parse_piece_here(batch);
      } else if (piece_event == piece->events.size()) {
        finish_piece();
      } else {
        const std::size_t n = std::min(piece->events.size() - piece_event, config.batch_size - batch.size());
        const auto from = piece->events.begin() + static_cast<std::ptrdiff_t>(piece_event);
        batch.insert(batch.end(), from, from + static_cast<std::ptrdiff_t>(n));
        piece_event += n;
      }
    }
    events_read += static_cast<std::int64_t>(batch.size());
    return !batch.empty();
  }

  void start_ahead() {
    ahead_file.reset(std::fopen(path.c_str(), "rb"));
    if (!ahead_file) throw InputError(lines.name(), std::string("cannot open: ") + std::strerror(errno));
    // Past the lines that finding the layout read (a TXT file's first row is handed out apart).
    line_number = lines.line_number();
    for (std::int64_t skipped = 0; skipped < line_number && !ahead_file_done;) {
      carry.resize(LineSource::chunk_bytes);
      carry.resize(std::fread(carry.data(), 1, carry.size(), ahead_file.get()));
      ahead_file_done = carry.empty();
      std::size_t at = 0;
      for (const char* nl; skipped < line_number &&
                           (nl = static_cast<const char*>(std::memchr(carry.data() + at, '\n', carry.size() - at)));) {
        at = static_cast<std::size_t>(nl - carry.data()) + 1;
        ++skipped;
      }
      carry.erase(0, skipped == line_number ? at : carry.size());
    }
    const auto threads = static_cast<std::size_t>(config.io_threads);  // the calling one among them
    pieces.resize(2 * threads);
    ahead = std::make_unique<io_detail::OrderedWorkQueue>(threads - 1, pieces.size(), [this](std::size_t slot) {
      layout == Layout::csv_microseconds ? parse_piece<true>(pieces[slot]) : parse_piece<false>(pieces[slot]);
    });
  }

  /// Reads the next piece's text: whole lines from `carry` on, about `piece_bytes`; false at the
  /// end of the file.
  bool read_piece(TextPiece& p) {
    p.size = 0;
    p.error.clear();
    if (ahead_file_done && carry.empty()) return false;
    if (p.text.size() < carry.size() + piece_bytes) p.text.resize(carry.size() + piece_bytes);
    std::memcpy(p.text.data(), carry.data(), carry.size());
    p.size = carry.size();
    carry.clear();
    for (;;) {
      if (!ahead_file_done) {
        const std::size_t got = std::fread(p.text.data() + p.size, 1, p.text.size() - p.size, ahead_file.get());
        p.size += got;
        if (got == 0) {
          ahead_file_done = true;
          if (std::ferror(ahead_file.get())) p.error = "read error";
        }
      }
      const std::string_view text(p.text.data(), p.size);
      const std::size_t nl = text.rfind('\n');
      if (nl != std::string_view::npos && !ahead_file_done) {
        carry.assign(text.substr(nl + 1));
        p.size = nl + 1;
        return true;
      }
      // Without a line end: the file's last line, or one too long (the parsing says so).
      if (ahead_file_done || p.size >= long_line_bytes) {
        ahead_file_done = true;
        return true;
      }
      p.text.resize(p.text.size() + piece_bytes);
    }
  }

  template <bool csv>
  void parse_piece(TextPiece& p) const {
    p.events.clear();
    p.plain = false;
    p.lines = 0;
    std::int64_t latest = std::numeric_limits<std::int64_t>::min();
    Event e;
    for (std::string_view rest(p.text.data(), p.size); !rest.empty(); ++p.lines) {
      std::string_view line = next_line(rest);
      if (line.size() >= long_line_bytes) return;
      if (line.ends_with('\r')) line.remove_suffix(1);
      if (parse_plain_row<csv>(line, e, latest, config.resolution)) {
        p.events.push_back(e);
      } else if (!io_detail::is_blank_or_comment(line)) {
        return;
      }
    }
    p.plain = true;
  }

  /// The first line of `rest`, without its "\n", which `rest` then starts after.
  static std::string_view next_line(std::string_view& rest) noexcept {
    const std::size_t nl = rest.find('\n');
    const std::string_view line = rest.substr(0, nl);
    rest.remove_prefix(nl == std::string_view::npos ? rest.size() : nl + 1);
    return line;
  }

  /// Takes the next parsed piece; false at the end.
  bool next_piece() {
    while (!ahead->full() && read_piece(pieces[ahead->next_slot()])) ahead->submit();
    if (ahead->in_flight() == 0) return false;
    piece = &pieces[ahead->take()];
    piece_event = piece_at = 0;
    if (piece->plain && !piece->events.empty() && piece->events.front().t < latest_t) piece->plain = false;
    if (piece->plain) {
      if (!piece->events.empty()) latest_t = piece->events.back().t;
      line_number += piece->lines;
    }
    return true;
  }

  /// Parses the rest of `piece` here, as `read` does, until `batch` is full.
  void parse_piece_here(EventBuffer& batch) {
    std::string_view rest(piece->text.data() + piece_at, piece->size - piece_at);
    Event e;
    while (batch.size() < config.batch_size) {
      if (rest.empty()) {
        finish_piece();
        return;
      }
      std::string_view line = next_line(rest);
      error_line = ++line_number;
      if (line.size() >= long_line_bytes)
        fail("line longer than " + std::to_string(LineSource::max_line_bytes) + " bytes");
      if (line.ends_with('\r')) line.remove_suffix(1);
      if (parse_plain_row(line, e)) {
        batch.push_back(e);
      } else if (!io_detail::is_blank_or_comment(line)) {
        parse_row(line, e);
        batch.push_back(e);
      }
    }
    piece_at = piece->size - rest.size();
  }

  /// Past a piece handed out whole: the next one, or the read error that ended the file.
  void finish_piece() {
    if (!piece->error.empty()) throw InputError(lines.name(), InputError::Unit::line, line_number + 1, piece->error);
    piece = nullptr;
  }
};

CsvEventReader::CsvEventReader(const std::filesystem::path& path, Config config)
    : state_(std::make_unique<State>(LineSource(path), config, path)) {}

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
