#include "evalt/io/events/event_file.hpp"

#include <algorithm>
#include <cctype>
#include <string>
#include <utility>

#include "evalt/core/error.hpp"
#include "evalt/io/bags/bag_reader.hpp"
#include "evalt/io/events/aedat4.hpp"
#include "evalt/io/events/csv_event_reader.hpp"
#include "evalt/io/events/csv_event_writer.hpp"
#include "evalt/io/events/jaer_aedat.hpp"
#include "evalt/io/events/prophesee_dat.hpp"
#include "evalt/io/events/prophesee_raw.hpp"
#include "io/ordered_work_queue.hpp"

namespace evalt {

namespace {

std::string lowercase_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

/// The AEDAT4 reader pulls events by a call of its own, beside its other streams.
class Aedat4Events final : public EventSource {
public:
  Aedat4Events(const std::filesystem::path& path, bool salvage, int io_threads)
      : reader(path, Aedat4ReaderConfig{.salvage = salvage, .io_threads = io_threads}) {}
  bool read(EventBuffer& batch) override { return reader.read_events(batch); }
  Aedat4Reader reader;
};

}  // namespace

bool is_aedat4_path(const std::filesystem::path& path) { return lowercase_extension(path) == ".aedat4"; }

struct EventFileReader::State {
  EventFileFormat format = EventFileFormat::text;
  std::unique_ptr<EventSource> events;
  // Beside `events`, by what it is, for the streams only some formats have.
  Aedat4Reader* aedat = nullptr;
  JaerAedatReader* jaer = nullptr;
  PropheseeRawReader* raw = nullptr;
  PropheseeDatReader* dat = nullptr;
  BagReader* bag = nullptr;
  cv::Size resolution{0, 0};
  bool resolution_declared = false;
  std::function<void(const std::string&)> on_salvaged;

  std::string salvage_summary() const {
    if (aedat) return aedat->salvage_summary();
    if (jaer) return jaer->salvage_summary();
    if (raw) return raw->salvage_summary();
    if (dat) return dat->salvage_summary();
    if (bag) return bag->container().salvage_summary();
    return {};
  }
};

EventFileReader::EventFileReader(const std::filesystem::path& path, EventFileOptions options)
    : state_(std::make_unique<State>()) {
  State& s = *state_;
  io_detail::check_io_threads("EventFileReader", options.io_threads);  // whatever the format
  s.format = detect_event_file_format(path);
  check_topics_are_for_a_bag(s.format, options.events_topic, options.imu_topic, options.pose_topic);
  s.on_salvaged = std::move(options.on_salvaged);
  switch (s.format) {
    case EventFileFormat::text: {
      CsvEventReaderConfig c;
      if (options.resolution) c.resolution = *options.resolution;
      c.io_threads = options.io_threads;
      s.events = std::make_unique<CsvEventReader>(path, c);
      s.resolution = options.resolution.value_or(cv::Size(0, 0));
      return;
    }
    case EventFileFormat::aedat4: {
      auto events = std::make_unique<Aedat4Events>(path, options.salvage, options.io_threads);
      const auto* stream = events->reader.event_stream();
      // Damage to the header's XML can leave no stream: that is no file of events, not an empty one.
      if (stream == nullptr) throw InputError(path.string(), "the header declares no event stream (type 'EVTS')");
      s.resolution = stream->resolution;
      s.aedat = &events->reader;
      s.events = std::move(events);
      break;
    }
    case EventFileFormat::jaer_aedat: {
      auto reader = std::make_unique<JaerAedatReader>(path, JaerAedatReaderConfig{.salvage = options.salvage});
      s.resolution = reader->resolution();
      s.jaer = reader.get();
      s.events = std::move(reader);
      break;
    }
    case EventFileFormat::prophesee_raw: {
      auto reader = std::make_unique<PropheseeRawReader>(path, PropheseeRawReaderConfig{.salvage = options.salvage});
      s.resolution = reader->resolution();
      s.raw = reader.get();
      s.events = std::move(reader);
      break;
    }
    case EventFileFormat::prophesee_dat: {
      auto reader = std::make_unique<PropheseeDatReader>(path, PropheseeDatReaderConfig{.salvage = options.salvage});
      s.resolution = reader->resolution();
      s.dat = reader.get();
      s.events = std::move(reader);
      break;
    }
    case EventFileFormat::ros1_bag:
    case EventFileFormat::mcap:
    case EventFileFormat::ros2_sqlite: {
      auto reader = std::make_unique<BagReader>(path, BagReaderConfig{.events_topic = options.events_topic,
                                                                      .imu_topic = options.imu_topic,
                                                                      .pose_topic = options.pose_topic,
                                                                      .salvage = options.salvage});
      if (!reader->events_topic()) {
        throw InputError(path.string(), "the recording has no topic of events (dvs_msgs/EventArray, "
                                        "prophesee_event_msgs/EventArray or event_camera_msgs/EventPacket)");
      }
      s.bag = reader.get();
      s.events = std::move(reader);
      // A bag declares its size in every event message: the first tells it.
      s.resolution = s.bag->resolution();
      break;
    }
  }
  s.resolution_declared = s.resolution.width > 0;
}

EventFileReader::~EventFileReader() = default;
EventFileReader::EventFileReader(EventFileReader&&) noexcept = default;
EventFileReader& EventFileReader::operator=(EventFileReader&&) noexcept = default;

bool EventFileReader::read(EventBuffer& batch) {
  State& s = *state_;
  if (s.events->read(batch)) {
    if (s.bag && s.resolution.width == 0) {
      s.resolution = s.bag->resolution();
      s.resolution_declared = s.resolution.width > 0;
    }
    return true;
  }
  if (s.on_salvaged) {
    const std::string summary = s.salvage_summary();
    if (!summary.empty()) std::exchange(s.on_salvaged, nullptr)(summary);
  }
  return false;
}
cv::Size EventFileReader::resolution() const noexcept { return state_->resolution; }
bool EventFileReader::resolution_declared() const noexcept { return state_->resolution_declared; }
EventFileFormat EventFileReader::format() const noexcept { return state_->format; }
std::vector<ImuSample> EventFileReader::imu() {
  const State& s = *state_;
  if (s.aedat) return s.aedat->read_imu();
  if (s.jaer) return s.jaer->imu();
  if (s.bag) return s.bag->imu();
  return {};
}
std::vector<PoseSample> EventFileReader::poses() { return state_->bag ? state_->bag->poses() : std::vector<PoseSample>{}; }

void check_given_resolution(const std::filesystem::path& in, const EventFileReader& reader,
                            const std::optional<cv::Size>& given) {
  // A binary recording declares its size: another one given would be ignored, and what is
  // written with it would hold events outside its sensor.
  if (!given || reader.format() == EventFileFormat::text || !reader.resolution_declared()) return;
  if (reader.resolution() == *given) return;
  throw ConfigError(in.string() + " declares a " + std::to_string(reader.resolution().width) + "x" +
                    std::to_string(reader.resolution().height) + " sensor; a size of " + std::to_string(given->width) +
                    "x" + std::to_string(given->height) + " is not used for it (--width and --height are for text input)");
}

void check_fits_aedat4(const std::filesystem::path& in, cv::Size size) {
  constexpr int most = 32767;  // AEDAT4's coordinates are int16
  if (size.width > most || size.height > most) {
    throw InputError(in.string(), "its " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                                      " sensor is larger than AEDAT4 holds (" + std::to_string(most) + " a side)");
  }
}

void convert_event_file(const std::filesystem::path& in, const std::filesystem::path& out,
                        const EventFileConversion& conversion) {
  EventBuffer batch;
  if (is_aedat4_path(out)) {
    const Aedat4Compression compression = parse_aedat4_compression(conversion.compression);
    cv::Size size = conversion.resolution.value_or(cv::Size(0, 0));
    if (size.width == 0) {
      EventFileReader probe(
          in, {.salvage = conversion.salvage, .events_topic = conversion.events_topic, .io_threads = conversion.io_threads});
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
    EventFileReader reader(in, {.resolution = conversion.resolution, .salvage = conversion.salvage,
                               .on_salvaged = conversion.on_salvaged, .events_topic = conversion.events_topic,
                               .imu_topic = conversion.imu_topic, .io_threads = conversion.io_threads});
    check_given_resolution(in, reader, conversion.resolution);
    const std::vector<ImuSample> imu = reader.imu();  // first, so that the salvage summary counts its damage
    check_fits_aedat4(in, size);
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
  EventFileReader reader(in, {.resolution = conversion.resolution, .salvage = conversion.salvage,
                               .on_salvaged = conversion.on_salvaged, .events_topic = conversion.events_topic,
                               .imu_topic = conversion.imu_topic, .io_threads = conversion.io_threads});
  check_given_resolution(in, reader, conversion.resolution);
  CsvEventWriter writer(out, ext == ".txt" ? EventTextLayout::txt_seconds : EventTextLayout::csv_microseconds);
  while (reader.read(batch)) writer.write(batch);
  writer.close();
}

}  // namespace evalt
