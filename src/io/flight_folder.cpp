#include "evalt/io/flight_folder.hpp"

#include <optional>
#include <string>
#include <system_error>
#include <utility>

#include "evalt/core/error.hpp"
#include "evalt/io/aedat4.hpp"
#include "evalt/io/camera_yaml.hpp"
#include "evalt/io/csv_event_writer.hpp"
#include "evalt/io/event_file.hpp"
#include "evalt/io/sample_csv.hpp"

namespace evalt {
namespace fs = std::filesystem;
namespace {

std::string size_text(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

/// The event file's stream, checked against the telemetry's time span as it goes.
class CoverageCheckedEvents final : public EventSource {
public:
  CoverageCheckedEvents(EventFileReader reader, const FlightFiles& files, const SampleSpan& telemetry)
      : reader_(std::move(reader)),
        events_name_(files.events.string()),
        telemetry_name_(files.telemetry.string()),
        telemetry_first_(telemetry.first_t),
        telemetry_last_(telemetry.last_t) {}

  bool read(EventBuffer& batch) override {
    while (reader_.read(batch)) {
      if (batch.empty()) continue;
      if (count_ == 0 && telemetry_last_ < batch.front().t) {
        throw InputError(telemetry_name_, "telemetry ends at " + std::to_string(telemetry_last_) +
                                              " us, before the first event at " + std::to_string(batch.front().t) +
                                              " us: it does not cover the flight (wrong clock? see --time-offset-us)");
      }
      count_ += batch.size();
      last_t_ = batch.back().t;
      return true;
    }
    if (count_ == 0) throw InputError(events_name_, "no events in the file");
    if (telemetry_first_ > last_t_) {
      throw InputError(telemetry_name_, "telemetry starts at " + std::to_string(telemetry_first_) +
                                            " us, after the last event at " + std::to_string(last_t_) +
                                            " us: it does not cover the flight (wrong clock? see --time-offset-us)");
    }
    return false;
  }

private:
  EventFileReader reader_;
  std::string events_name_, telemetry_name_;
  std::int64_t telemetry_first_, telemetry_last_;
  std::size_t count_ = 0;
  std::int64_t last_t_ = 0;
};

template <class Sample>
SampleSpan span_of(const std::vector<Sample>& samples);

/// A sensor CSV opened for a run, with its extent. A regular file is read once through to
/// check it (constant memory) and then streamed; a pipe can be read only once, so it is read
/// into memory.
template <class Sample>
std::unique_ptr<SampleSource<Sample>> open_sample_csv(const fs::path& path, std::int64_t offset_us, SampleSpan& span) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    SampleCsvReader<Sample> csv(path, offset_us);
    std::vector<Sample> all = read_all(csv);
    span = span_of(all);
    return std::make_unique<SampleVectorSource<Sample>>(std::move(all));
  }
  SampleCsvReader<Sample> csv(path, offset_us);
  span = {};
  while (const Sample* s = csv.next()) {
    if (span.samples++ == 0) span.first_t = s->t;
    span.last_t = s->t;
  }
  return std::make_unique<SampleCsvReader<Sample>>(path, offset_us);
}

template <class Sample>
SampleSpan span_of(const std::vector<Sample>& samples) {
  if (samples.empty()) return {};
  return {static_cast<std::int64_t>(samples.size()), samples.front().t, samples.back().t};
}

}  // namespace

FlightLogs RecordedFlight::read_logs() {
  FlightLogs logs;
  if (imu) logs.imu = read_all(*imu);
  if (telemetry) logs.telemetry = read_all(*telemetry);
  if (truth) logs.truth = read_all(*truth);
  return logs;
}

FlightFiles find_flight_files(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir.string(), "not a flight folder (no such directory)");
  FlightFiles files;
  for (const char* name : {"events.aedat4", "events.csv", "events.txt"}) {
    if (fs::exists(dir / name, ec)) {
      files.events = dir / name;
      break;
    }
  }
  if (files.events.empty())
    throw InputError(dir.string(), "flight folder has no events.aedat4, events.csv or events.txt");
  if (fs::exists(dir / "imu.csv", ec)) files.imu = dir / "imu.csv";
  files.telemetry = dir / "telemetry.csv";
  if (fs::exists(dir / "rtk.csv", ec)) files.truth = dir / "rtk.csv";
  files.camera = dir / "camera.yaml";
  if (fs::exists(dir / "config.yaml", ec)) files.config = dir / "config.yaml";
  return files;
}

FlightFiles resolve_flight_files(const fs::path& folder, const FlightFiles& given) {
  FlightFiles files = folder.empty() ? FlightFiles{} : find_flight_files(folder);
  for (auto [from, to] : {std::pair{&given.events, &files.events},
                          {&given.imu, &files.imu},
                          {&given.telemetry, &files.telemetry},
                          {&given.truth, &files.truth},
                          {&given.camera, &files.camera},
                          {&given.config, &files.config}}) {
    if (!from->empty()) *to = *from;
  }
  if (files.events.empty()) throw ConfigError("no events file: give a flight folder or the events file (--events)");
  if (files.camera.empty()) throw ConfigError("no camera file: give a flight folder with camera.yaml or --camera");
  if (files.telemetry.empty()) {
    throw ConfigError("no telemetry file: give a flight folder with telemetry.csv or --telemetry");
  }
  return files;
}

RecordedFlight read_flight(const FlightFiles& files, std::int64_t time_offset_us, EventFileOptions events,
                           std::optional<double> tilt_deg) {
  if (files.events.empty()) throw ConfigError("read_flight: no events file given");
  if (files.camera.empty()) throw ConfigError("read_flight: no camera file given");
  if (files.telemetry.empty()) throw ConfigError("read_flight: no telemetry file given");
  RecordedFlight flight;
  flight.files = files;
  flight.camera = read_camera_yaml(files.camera, tilt_deg);
  // t_imu = t_cam + shift: the IMU's times come onto the camera's clock.
  const std::int64_t imu_offset_us = shifted_time(time_offset_us, -flight.camera.imu_time_shift_us);
  events.resolution = flight.camera.resolution;
  EventFileReader reader(files.events, std::move(events));
  if (reader.is_aedat4() && reader.resolution().width > 0 && reader.resolution() != flight.camera.resolution) {
    throw InputError(files.events.string(), "sensor is " + size_text(reader.resolution()) +
                                                " but the camera YAML says " + size_text(flight.camera.resolution));
  }
  if (files.imu.empty()) {
    std::vector<ImuSample> imu = reader.imu();
    shift_times(imu, imu_offset_us);
    flight.imu_span = span_of(imu);
    flight.imu = std::make_unique<SampleVectorSource<ImuSample>>(std::move(imu));
  } else {
    flight.imu = open_sample_csv<ImuSample>(files.imu, imu_offset_us, flight.imu_span);
  }
  if (flight.imu_span.samples == 0) {
    throw InputError(files.imu.empty() ? files.events.string() : files.imu.string(), "no IMU samples (give --imu)");
  }
  flight.telemetry = open_sample_csv<TelemetrySample>(files.telemetry, time_offset_us, flight.telemetry_span);
  if (flight.telemetry_span.samples == 0) throw InputError(files.telemetry.string(), "no telemetry samples");
  if (!files.truth.empty()) {
    flight.truth = open_sample_csv<GroundTruthSample>(files.truth, time_offset_us, flight.truth_span);
    if (flight.truth_span.samples == 0) flight.truth.reset();
  }
  flight.events = std::make_unique<CoverageCheckedEvents>(std::move(reader), files, flight.telemetry_span);
  return flight;
}

RecordedFlight read_flight_folder(const fs::path& dir, std::int64_t time_offset_us) {
  return read_flight(find_flight_files(dir), time_offset_us);
}

void write_flight_folder(const fs::path& dir, const CameraModel& camera, EventSource& events, const FlightLogs& logs,
                         const FlightFolderOptions& options) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir.string(), "cannot create the output folder: " + ec.message());
  std::optional<Aedat4Writer> aedat;
  std::optional<CsvEventWriter> csv;
  if (options.format == FlightEventFormat::aedat4) {
    aedat.emplace(dir / "events.aedat4", Aedat4WriterConfig{.compression = Aedat4Compression::lz4,
                                                            .resolution = camera.resolution,
                                                            .source = options.source,
                                                            .with_imu_stream = false});
  } else {
    csv.emplace(dir / "events.csv");
  }
  EventBuffer batch;
  while (events.read(batch)) {
    if (aedat)
      aedat->write_events(batch);
    else
      csv->write(batch);
    if (options.after_batch) options.after_batch();
  }
  write_imu_csv(dir / "imu.csv", logs.imu);
  write_telemetry_csv(dir / "telemetry.csv", logs.telemetry);
  if (!logs.truth.empty()) write_ground_truth_csv(dir / "rtk.csv", logs.truth);
  write_camera_yaml(dir / "camera.yaml", camera);
  if (aedat)
    aedat->close();
  else
    csv->close();
}

}  // namespace evalt
