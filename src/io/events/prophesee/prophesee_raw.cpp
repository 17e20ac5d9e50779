#include "evalt/io/events/prophesee_raw.hpp"

#include <algorithm>
#include <cstdio>
#include <optional>
#include <variant>

#include "io/binary_file.hpp"
#include "evalt/core/error.hpp"
#include "evt2_decoder.hpp"
#include "percent_header.hpp"

namespace evalt {

std::string_view to_string(PropheseeEncoding e) noexcept {
  switch (e) {
    case PropheseeEncoding::evt2:
      return "EVT 2.0";
    case PropheseeEncoding::evt21:
      return "EVT 2.1";
    case PropheseeEncoding::evt3:
      return "EVT 3.0";
  }
  return "?";
}

namespace {

using prophesee::PercentHeader;

constexpr std::size_t block_bytes = 1 << 20;  // a multiple of every word size

struct RawLayout {
  std::optional<PropheseeEncoding> encoding;
  bool legacy_halves = false;
  cv::Size geometry{0, 0};
};

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> parts;
  for (std::size_t start = 0;;) {
    const std::size_t end = s.find(sep, start);
    parts.push_back(s.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start));
    if (end == std::string_view::npos) return parts;
    start = end + 1;
  }
}

cv::Size parse_geometry(std::string_view text) {
  const std::size_t x = text.find('x');
  if (x == std::string_view::npos) return {0, 0};
  const int w = prophesee::parse_pixels(text.substr(0, x)), h = prophesee::parse_pixels(text.substr(x + 1));
  return w < 0 || h < 0 ? cv::Size(0, 0) : cv::Size(w, h);
}

// Takes the encoding and the geometry from the header, refusing what disagrees.
RawLayout raw_layout(const PercentHeader& header, const std::string& name) {
  RawLayout layout;
  const auto fail = [&](std::int64_t at, const std::string& message) {
    throw InputError(name, InputError::Unit::byte, at, message);
  };
  const auto set_encoding = [&](PropheseeEncoding e, const PercentHeader::Field& f) {
    if (layout.encoding && *layout.encoding != e)
      fail(f.offset, "the header names two encodings, " + std::string(to_string(*layout.encoding)) + " and " +
                         std::string(to_string(e)));
    layout.encoding = e;
  };
  const auto set_geometry = [&](cv::Size g, const PercentHeader::Field& f) {
    if (g.width <= 0) fail(f.offset, "bad sensor size in '% " + f.key + " " + f.value + "'");
    if (layout.geometry.width > 0 && layout.geometry != g)
      fail(f.offset, "the header gives two sensor sizes, " + std::to_string(layout.geometry.width) + "x" +
                         std::to_string(layout.geometry.height) + " and " + std::to_string(g.width) + "x" +
                         std::to_string(g.height));
    layout.geometry = g;
  };
  for (const PercentHeader::Field& f : header.fields) {
    if (f.key == "evt") {
      if (f.value == "2.0")
        set_encoding(PropheseeEncoding::evt2, f);
      else if (f.value == "2.1")
        set_encoding(PropheseeEncoding::evt21, f);
      else if (f.value == "3.0")
        set_encoding(PropheseeEncoding::evt3, f);
      else
        fail(f.offset, "encoding 'evt " + f.value + "' is not read (EVT 2.0, 2.1 and 3.0 are)");
    } else if (f.key == "format") {
      const std::vector<std::string_view> parts = split(f.value, ';');
      const std::string format(parts[0]);
      if (format == "EVT2")
        set_encoding(PropheseeEncoding::evt2, f);
      else if (format == "EVT21")
        set_encoding(PropheseeEncoding::evt21, f);
      else if (format == "EVT3")
        set_encoding(PropheseeEncoding::evt3, f);
      else
        fail(f.offset, "encoding '" + format + "' is not read (EVT2, EVT21 and EVT3 are)");
      int width = 0, height = 0;
      for (std::size_t i = 1; i < parts.size(); ++i) {
        const std::size_t eq = parts[i].find('=');
        const std::string_view key = parts[i].substr(0, eq);
        const std::string_view value = eq == std::string_view::npos ? std::string_view() : parts[i].substr(eq + 1);
        if (key == "width" || key == "height") {
          const int v = prophesee::parse_pixels(value);
          if (v < 0) fail(f.offset, "bad " + std::string(key) + " '" + std::string(value) + "' in the format line");
          (key == "width" ? width : height) = v;
        } else if (key == "endianness") {
          if (value == "legacy")
            layout.legacy_halves = true;
          else if (value != "little")
            fail(f.offset, "endianness '" + std::string(value) + "' is not read");
        }
      }
      if ((width > 0) != (height > 0)) fail(f.offset, "the format line gives only one of width and height");
      if (width > 0) set_geometry({width, height}, f);
    } else if (f.key == "geometry") {
      set_geometry(parse_geometry(f.value), f);
    }
  }
  if (!layout.encoding) fail(0, "the header names no encoding (no '% evt' or '% format' line): not a RAW file?");
  return layout;
}

using AnyDecoder = std::variant<prophesee::Evt2Decoder, prophesee::Evt21Decoder, Evt3Decoder>;

AnyDecoder make_decoder(const RawLayout& layout, const std::string& name, const EvtDecoderConfig& config,
                        std::int64_t offset) {
  switch (*layout.encoding) {
    case PropheseeEncoding::evt2:
      return AnyDecoder(std::in_place_index<0>, name, config, offset);
    case PropheseeEncoding::evt21:
      return AnyDecoder(std::in_place_index<1>, name, config, layout.legacy_halves, offset);
    case PropheseeEncoding::evt3:
      break;
  }
  return AnyDecoder(std::in_place_index<2>, name, config, offset);
}

}  // namespace

struct PropheseeRawReader::State {
  std::string name;
  Config config;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file{nullptr, &std::fclose};
  std::int64_t file_size = 0;
  std::vector<std::pair<std::string, std::string>> header;
  std::int64_t data_offset = 0, data_end = 0, next_read = 0;
  RawLayout layout;
  cv::Size resolution;
  std::optional<AnyDecoder> decoder;
  std::size_t word_bytes = 2, max_events_per_word = 12;
  std::vector<std::uint8_t> block;
  std::size_t block_pos = 0, block_len = 0;
  std::string salvage_note;
};

PropheseeRawReader::PropheseeRawReader(const std::filesystem::path& path, Config config)
    : state_(std::make_unique<State>()) {
  State& s = *state_;
  prophesee::check_reader_config("PropheseeRawReader", config.batch_size, config.reorder_tolerance_us, config.resolution);
  const cv::Size r = config.resolution;
  s.name = path.string();
  s.config = config;
  s.file.reset(io_detail::open_seekable(path, s.name, s.file_size));
  const PercentHeader header = prophesee::read_percent_header(s.file.get(), s.file_size, s.name);
  if (header.size == 0) throw InputError(s.name, InputError::Unit::byte, 0, "no RAW header ('% ' lines)");
  for (const auto& f : header.fields) s.header.emplace_back(f.key, f.value);
  s.layout = raw_layout(header, s.name);
  s.resolution = r.width > 0 ? r : s.layout.geometry;
  if (s.resolution.width <= 0)
    throw InputError(s.name, InputError::Unit::byte, 0,
                     "the header gives no sensor size (no '% geometry' line, no width and height in '% format'): "
                     "give the resolution");
  s.data_offset = s.next_read = header.size;
  s.decoder.emplace(make_decoder(s.layout, s.name, {s.resolution, config.reorder_tolerance_us}, header.size));
  std::visit(
      [&](const auto& d) {
        s.word_bytes = static_cast<std::size_t>(d.word_bytes);
        s.max_events_per_word = static_cast<std::size_t>(d.max_events_per_word);
      },
      *s.decoder);
  const auto cut = static_cast<std::int64_t>(static_cast<std::size_t>(s.file_size - s.data_offset) % s.word_bytes);
  s.data_end = s.file_size - cut;
  if (cut != 0) {
    const std::string message = "truncated file: the last word has " + std::to_string(cut) + " of its " +
                                std::to_string(s.word_bytes) + " bytes";
    if (!config.salvage) throw InputError(s.name, InputError::Unit::byte, s.data_end, message);
    s.salvage_note = "byte " + std::to_string(s.data_end) + ": " + message + ", left out";
  }
  s.block.resize(static_cast<std::size_t>(std::min<std::int64_t>(s.data_end - s.data_offset, block_bytes)));
}

PropheseeRawReader::~PropheseeRawReader() = default;
PropheseeRawReader::PropheseeRawReader(PropheseeRawReader&&) noexcept = default;
PropheseeRawReader& PropheseeRawReader::operator=(PropheseeRawReader&&) noexcept = default;

bool PropheseeRawReader::read(EventBuffer& batch) {
  batch.clear();
  State& s = *state_;
  const std::size_t limit = s.config.batch_size;
  for (;;) {
    if (s.block_pos == s.block_len) {
      if (s.next_read >= s.data_end) break;
      const auto n = static_cast<std::size_t>(std::min<std::int64_t>(s.data_end - s.next_read, block_bytes));
      prophesee::read_at(s.file.get(), s.next_read, s.block.data(), n, s.name);
      s.next_read += static_cast<std::int64_t>(n);
      s.block_pos = 0;
      s.block_len = n;
    }
    const std::size_t room = limit > batch.size() ? limit - batch.size() : 0;
    if (!batch.empty() && (room < s.max_events_per_word || batch.size() >= limit - limit / 8)) break;
    // No more words than the batch has room for, at their fullest.
    const std::size_t words = std::max<std::size_t>(1, room / s.max_events_per_word);
    const std::size_t chunk = std::min(s.block_len - s.block_pos, words * s.word_bytes);
    const std::span<const std::uint8_t> bytes(s.block.data() + s.block_pos, chunk);
    std::visit([&](auto& d) { d.decode(bytes, batch); }, *s.decoder);
    s.block_pos += chunk;
  }
  return !batch.empty();
}

PropheseeEncoding PropheseeRawReader::encoding() const noexcept { return *state_->layout.encoding; }
std::string_view PropheseeRawReader::encoding_name() const noexcept { return to_string(encoding()); }
cv::Size PropheseeRawReader::resolution() const noexcept { return state_->resolution; }
const std::vector<std::pair<std::string, std::string>>& PropheseeRawReader::header() const noexcept {
  return state_->header;
}
std::int64_t PropheseeRawReader::data_offset() const noexcept { return state_->data_offset; }
const EvtDecoderCounts& PropheseeRawReader::counts() const noexcept {
  return std::visit([](const auto& d) -> const EvtDecoderCounts& { return d.counts(); }, *state_->decoder);
}
PropheseeSummary PropheseeRawReader::summary() const {
  return {std::string(encoding_name()), state_->resolution, counts(), state_->file_size};
}
std::string PropheseeRawReader::salvage_summary() const { return state_->salvage_note; }

bool is_prophesee_raw(std::span<const std::uint8_t> first_bytes) noexcept {
  try {
    prophesee::PercentHeader header;
    std::int64_t at = 0;
    (void)prophesee::parse_percent_header(first_bytes, false, header, at);
    return header.find("evt") != nullptr || header.find("format") != nullptr;
  } catch (...) {
    return false;  // out of memory for the header's lines: not worth a dispatch
  }
}

}  // namespace evalt
