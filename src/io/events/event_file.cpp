#include "evalt/io/events/event_file.hpp"

#include <algorithm>
#include <cctype>
#include <string>
#include <utility>

#include "evalt/core/error.hpp"
#include "evalt/io/events/aedat4.hpp"
#include "evalt/io/events/csv_event_reader.hpp"
#include "evalt/io/events/csv_event_writer.hpp"

namespace evalt {

namespace {

std::string lowercase_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace

bool is_aedat4_path(const std::filesystem::path& path) { return lowercase_extension(path) == ".aedat4"; }

struct EventFileReader::State {
  std::optional<CsvEventReader> csv;
  std::optional<Aedat4Reader> aedat;
  cv::Size resolution{0, 0};
  std::function<void(const std::string&)> on_salvaged;
};

EventFileReader::EventFileReader(const std::filesystem::path& path, EventFileOptions options)
    : state_(std::make_unique<State>()) {
  if (is_aedat4_path(path)) {
    state_->aedat.emplace(path, Aedat4ReaderConfig{.salvage = options.salvage});
    const auto* s = state_->aedat->event_stream();
    // Damage to the header's XML can leave no stream: that is no file of events, not an empty one.
    if (s == nullptr) throw InputError(path.string(), "the header declares no event stream (type 'EVTS')");
    state_->resolution = s->resolution;
    state_->on_salvaged = std::move(options.on_salvaged);
  } else {
    CsvEventReaderConfig c;
    if (options.resolution) c.resolution = *options.resolution;
    state_->csv.emplace(path, c);
    state_->resolution = options.resolution.value_or(cv::Size(0, 0));
  }
}

EventFileReader::~EventFileReader() = default;
EventFileReader::EventFileReader(EventFileReader&&) noexcept = default;
EventFileReader& EventFileReader::operator=(EventFileReader&&) noexcept = default;

bool EventFileReader::read(EventBuffer& batch) {
  if (!state_->aedat) return state_->csv->read(batch);
  if (state_->aedat->read_events(batch)) return true;
  if (state_->on_salvaged) {
    const std::string summary = state_->aedat->salvage_summary();
    if (!summary.empty()) std::exchange(state_->on_salvaged, nullptr)(summary);
  }
  return false;
}
cv::Size EventFileReader::resolution() const noexcept { return state_->resolution; }
bool EventFileReader::is_aedat4() const noexcept { return state_->aedat.has_value(); }
std::vector<ImuSample> EventFileReader::imu() {
  return state_->aedat ? state_->aedat->read_imu() : std::vector<ImuSample>{};
}

void convert_event_file(const std::filesystem::path& in, const std::filesystem::path& out,
                        const EventFileConversion& conversion) {
  EventBuffer batch;
  if (is_aedat4_path(out)) {
    const Aedat4Compression compression = parse_aedat4_compression(conversion.compression);
    cv::Size size = conversion.resolution.value_or(cv::Size(0, 0));
    if (size.width == 0) {
      EventFileReader probe(in, {.salvage = conversion.salvage});
      size = probe.resolution();
      if (size.width == 0) {
        int max_x = 0, max_y = 0;
        while (probe.read(batch)) {
          for (const Event& e : batch) {
            max_x = std::max<int>(max_x, e.x);
            max_y = std::max<int>(max_y, e.y);
          }
        }
        size = {max_x + 1, max_y + 1};
      }
    }
    EventFileReader reader(in, {conversion.resolution, conversion.salvage, conversion.on_salvaged});
    const std::vector<ImuSample> imu = reader.imu();  // first, so that the salvage summary counts its damage
    Aedat4Writer writer(out, {.compression = compression, .resolution = size});
    while (reader.read(batch)) writer.write_events(batch);
    writer.write_imu(imu);
    writer.close();
    return;
  }
  const std::string ext = lowercase_extension(out);
  if (ext != ".csv" && ext != ".txt") {
    throw ConfigError("cannot tell the output format of '" + out.string() + "': name it .aedat4, .csv or .txt");
  }
  EventFileReader reader(in, {conversion.resolution, conversion.salvage, conversion.on_salvaged});
  CsvEventWriter writer(out, ext == ".txt" ? EventTextLayout::txt_seconds : EventTextLayout::csv_microseconds);
  while (reader.read(batch)) writer.write(batch);
  writer.close();
}

}  // namespace evalt
