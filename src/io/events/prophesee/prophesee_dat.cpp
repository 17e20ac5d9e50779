#include "evalt/io/events/prophesee_dat.hpp"

#include <algorithm>
#include <cstdio>
#include <optional>

#include "io/binary_file.hpp"
#include "evalt/core/error.hpp"
#include "evt2_decoder.hpp"
#include "percent_header.hpp"

namespace evalt {

namespace {

constexpr std::size_t record_bytes = 8;
constexpr std::size_t block_records = (1 << 20) / record_bytes;
constexpr std::int64_t time_period_us = std::int64_t{1} << 32;

std::string_view type_name(int type) noexcept {
  switch (type) {
    case 0:
      return "Event2d";
    case 12:
      return "EventCD";
    case 14:
      return "EventExtTrigger";
    default:
      return {};
  }
}

}  // namespace

struct PropheseeDatReader::State {
  std::string name;
  Config config;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file{nullptr, &std::fclose};
  std::int64_t file_size = 0;
  std::vector<std::pair<std::string, std::string>> header;
  std::int64_t data_offset = 0, data_end = 0, next_read = 0;
  int type = 12;
  cv::Size resolution;
  std::optional<EvtStreamChecks> checks;
  EvtDecoderCounts counts;
  std::vector<std::uint8_t> block;
  std::size_t block_pos = 0, block_len = 0;
  std::int64_t period_start = 0;
  std::uint32_t last_raw_t = 0;
  bool have_time = false;
  std::string salvage_note;

  void decode(std::span<const std::uint8_t> bytes, std::int64_t offset, EventBuffer& out);
};

void PropheseeDatReader::State::decode(std::span<const std::uint8_t> bytes, std::int64_t offset, EventBuffer& out) {
  const std::size_t before = out.size();
  try {
    for (std::size_t i = 0; i + record_bytes <= bytes.size(); i += record_bytes, offset += record_bytes) {
      const std::uint32_t raw_t = prophesee::load_le32(bytes.data() + i);
      const std::uint32_t packed = prophesee::load_le32(bytes.data() + i + 4);
      // A fall by more than half the range is the 32-bit counter wrapping.
      if (have_time && raw_t < last_raw_t && last_raw_t - raw_t > (1u << 31)) [[unlikely]] {
        period_start += time_period_us;
        ++counts.time_wraps;
      }
      have_time = true;
      last_raw_t = raw_t;
      const std::uint32_t x = packed & 0x3FFFu, y = (packed >> 14) & 0x3FFFu, p = packed >> 28;
      if (p > 1) [[unlikely]]
        checks->fail(offset, "polarity " + std::to_string(p) + " (0 or 1 expected)");
      checks->check_pixels(x, y, offset);
      out.push_back({checks->stamp(period_start + raw_t, offset), static_cast<std::uint16_t>(x),
                     static_cast<std::uint16_t>(y), static_cast<std::uint8_t>(p)});
    }
  } catch (...) {
    checks->finish(counts, out, before);
    throw;
  }
  checks->finish(counts, out, before);
}

PropheseeDatReader::PropheseeDatReader(const std::filesystem::path& path, Config config)
    : state_(std::make_unique<State>()) {
  State& s = *state_;
  prophesee::check_reader_config("PropheseeDatReader", config.batch_size, config.reorder_tolerance_us, config.resolution);
  const cv::Size r = config.resolution;
  s.name = path.string();
  s.config = config;
  s.file.reset(io_detail::open_seekable(path, s.name, s.file_size));
  const prophesee::PercentHeader header = prophesee::read_percent_header(s.file.get(), s.file_size, s.name);
  const auto fail = [&](std::int64_t at, const std::string& message) {
    throw InputError(s.name, InputError::Unit::byte, at, message);
  };
  for (const auto& f : header.fields) s.header.emplace_back(f.key, f.value);

  const prophesee::PercentHeader::Field* contents = header.find("Data");
  const std::string_view lead = "file containing ";
  if (contents == nullptr || contents->value.rfind(lead, 0) != 0)
    fail(0, "no '% Data file containing ...' line: not a DAT file?");
  const std::string what = contents->value.substr(lead.size());
  if (what != "CD events" && what != "Event2D events")
    fail(contents->offset, "holds " + what + "; only CD (and Event2D) events are read");
  const prophesee::PercentHeader::Field* version = header.find("Version");
  if (version == nullptr) fail(0, "no '% Version' line");
  if (version->value != "2") fail(version->offset, "version " + version->value + " is not read (2 is)");

  const prophesee::PercentHeader::Field* width = header.find("Width");
  const prophesee::PercentHeader::Field* height = header.find("Height");
  cv::Size geometry(0, 0);
  if ((width == nullptr) != (height == nullptr))
    fail((width ? width : height)->offset, "the header gives only one of Width and Height");
  if (width != nullptr) {
    geometry = {prophesee::parse_pixels(width->value), prophesee::parse_pixels(height->value)};
    if (geometry.width < 0) fail(width->offset, "bad Width '" + width->value + "'");
    if (geometry.height < 0) fail(height->offset, "bad Height '" + height->value + "'");
  }
  s.resolution = r.width > 0 ? r : geometry;
  if (s.resolution.width <= 0)
    fail(0, "the header gives no sensor size (no '% Width' and '% Height' lines): give the resolution");

  std::uint8_t type_and_size[2];
  if (s.file_size < header.size + 2)
    fail(header.size, "the file ends before the event type and size bytes (truncated file?)");
  prophesee::read_at(s.file.get(), header.size, type_and_size, 2, s.name);
  s.type = type_and_size[0];
  if (s.type != 0 && s.type != 12) {
    const std::string_view name = type_name(s.type);
    fail(header.size, "event type " + (name.empty() ? std::to_string(s.type) : std::string(name)) +
                          " is not read (EventCD and Event2d are)");
  }
  if (type_and_size[1] != record_bytes)
    fail(header.size + 1, "event size " + std::to_string(type_and_size[1]) + " (8 expected)");
  s.data_offset = s.next_read = header.size + 2;
  s.checks.emplace(s.name, EvtDecoderConfig{s.resolution, config.reorder_tolerance_us});

  const auto cut = static_cast<std::int64_t>(static_cast<std::size_t>(s.file_size - s.data_offset) % record_bytes);
  s.data_end = s.file_size - cut;
  if (cut != 0) {
    const std::string message = "truncated file: the last record has " + std::to_string(cut) + " of its 8 bytes";
    if (!config.salvage) fail(s.data_end, message);
    s.salvage_note = "byte " + std::to_string(s.data_end) + ": " + message + ", left out";
  }
  s.block.resize(static_cast<std::size_t>(
      std::min<std::int64_t>(s.data_end - s.data_offset, static_cast<std::int64_t>(block_records * record_bytes))));
}

PropheseeDatReader::~PropheseeDatReader() = default;
PropheseeDatReader::PropheseeDatReader(PropheseeDatReader&&) noexcept = default;
PropheseeDatReader& PropheseeDatReader::operator=(PropheseeDatReader&&) noexcept = default;

bool PropheseeDatReader::read(EventBuffer& batch) {
  batch.clear();
  State& s = *state_;
  while (batch.size() < s.config.batch_size) {
    if (s.block_pos == s.block_len) {
      if (s.next_read >= s.data_end) break;
      const auto n = static_cast<std::size_t>(
          std::min<std::int64_t>(s.data_end - s.next_read, static_cast<std::int64_t>(s.block.size())));
      prophesee::read_at(s.file.get(), s.next_read, s.block.data(), n, s.name);
      s.next_read += static_cast<std::int64_t>(n);
      s.block_pos = 0;
      s.block_len = n;
    }
    const std::size_t chunk = std::min(s.block_len - s.block_pos, (s.config.batch_size - batch.size()) * record_bytes);
    const std::int64_t offset = s.next_read - static_cast<std::int64_t>(s.block_len - s.block_pos);
    s.decode({s.block.data() + s.block_pos, chunk}, offset, batch);
    s.block_pos += chunk;
  }
  return !batch.empty();
}

cv::Size PropheseeDatReader::resolution() const noexcept { return state_->resolution; }
std::string_view PropheseeDatReader::event_type_name() const noexcept { return type_name(state_->type); }
const std::vector<std::pair<std::string, std::string>>& PropheseeDatReader::header() const noexcept {
  return state_->header;
}
std::int64_t PropheseeDatReader::data_offset() const noexcept { return state_->data_offset; }
const EvtDecoderCounts& PropheseeDatReader::counts() const noexcept { return state_->counts; }
PropheseeSummary PropheseeDatReader::summary() const {
  return {"DAT (" + std::string(event_type_name()) + ")", state_->resolution, state_->counts, state_->file_size};
}
std::string PropheseeDatReader::salvage_summary() const { return state_->salvage_note; }

bool is_prophesee_dat(std::span<const std::uint8_t> first_bytes) noexcept {
  try {
    prophesee::PercentHeader header;
    std::int64_t at = 0;
    (void)prophesee::parse_percent_header(first_bytes, false, header, at);
    const prophesee::PercentHeader::Field* f = header.find("Data");
    return f != nullptr && f->value.rfind("file containing ", 0) == 0;
  } catch (...) {
    return false;
  }
}

}  // namespace evalt
