#include "evalt/evaluation/flight_run.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <optional>
#include <system_error>
#include <utility>

#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/evaluation/flow_video.hpp"
#include "evalt/evaluation/metrics.hpp"
#include "evalt/evaluation/plot.hpp"
#include "evalt/evaluation/report.hpp"
#include "evalt/mavlink/tlog.hpp"
#include "evalt/pipeline/pipeline.hpp"

namespace evalt {

namespace {

/// The sensors are pulled this far ahead of the newest event, and kept from this far behind
/// the first (with the last sample before, which a lookup across a gap needs).
constexpr std::int64_t sensor_lookahead_us = 1'000'000;
/// The last slice is flushed at its full window, which can reach this far past the newest
/// event (the slicer's longest window).
constexpr std::int64_t longest_window_us = 10'000'000;

/// Pulls one sensor stream into the pipeline just ahead of the events, a chunk at a time.
template <class Sample>
class SensorFeed {
public:
  explicit SensorFeed(SampleSource<Sample>& source) : source_(&source) {}

  /// Pushes samples until one is later than `t` or the stream ends. Samples before `from`
  /// are dropped but for the last of them: a long log before the events costs no memory.
  template <class Push>
  void until(std::int64_t from, std::int64_t t, Push&& push) {
    while (!ended_ && !(any_ && last_t_ > t)) {
      const Sample* s = source_->next();
      if (s == nullptr) {
        ended_ = true;
        break;
      }
      if (!any_ && s->t < from) {
        held_ = *s;
        continue;
      }
      if (!any_ && held_) {
        chunk_.push_back(*held_);
        held_.reset();
      }
      chunk_.push_back(*s);
      last_t_ = s->t;
      any_ = true;
    }
    if (!any_ && ended_ && held_) {
      chunk_.push_back(*held_);
      held_.reset();
    }
    if (chunk_.empty()) return;
    push(std::span<const Sample>(chunk_));
    chunk_.clear();
  }

private:
  SampleSource<Sample>* source_;
  std::vector<Sample> chunk_;
  std::optional<Sample> held_;
  std::int64_t last_t_ = 0;
  bool any_ = false, ended_ = false;

public:
  /// The time of the last sample pushed; none before the first.
  std::optional<std::int64_t> last_t() const { return any_ ? std::optional(last_t_) : std::nullopt; }
};

/// `t + d`, saturated.
std::int64_t plus(std::int64_t t, std::int64_t d) {
  constexpr auto lo = std::numeric_limits<std::int64_t>::min(), hi = std::numeric_limits<std::int64_t>::max();
  return d >= 0 ? (t > hi - d ? hi : t + d) : (t < lo - d ? lo : t + d);
}

}  // namespace

std::optional<mavlink::AltitudeEstimate> autopilot_estimate(const SliceResult& r) {
  if (r.state != AltitudeState::fresh || !r.altitude_m) return std::nullopt;
  return mavlink::AltitudeEstimate{.t_us = r.t_us,
                                   .ready_us = plus(r.t_us, r.window_us / 2),
                                   .altitude_m = *r.altitude_m,
                                   .sigma_m = r.altitude_sigma_m.value_or(std::numeric_limits<double>::quiet_NaN()),
                                   .roll_rad = r.roll_rad,
                                   .pitch_rad = r.pitch_rad,
                                   .synced_t_us = {}};
}

FlightRun run_flight(const CameraModel& camera, EventSource& events, FlightSensors sensors,
                     const PipelineConfig& config, const FlightRunOptions& options) {
  namespace fs = std::filesystem;
  FlightRun run;
  const bool video = !options.video_dir.empty();
  if (video) {
    std::error_code ec;
    fs::create_directories(options.video_dir, ec);
    if (ec) throw InputError(options.video_dir.string(), "cannot create the video folder: " + ec.message());
  }
  std::optional<TraceCsvWriter> trace_csv;
  if (!options.trace_csv.empty()) trace_csv.emplace(options.trace_csv, sensors.truth != nullptr, sheds(config));
  SampleViewSource<GroundTruthSample> no_truth({});
  TruthCursor truth(sensors.truth != nullptr ? *sensors.truth : no_truth);
  MetricsAccumulator metrics(options.min_gt_m);
  PlotRows plot;
  std::int64_t slices = 0;
  std::int64_t trailing_without_altitude = 0;  // the slices since the last one with an altitude
  std::optional<mavlink::TlogWriter> tlog;
  std::optional<mavlink::AltitudeOutput> autopilot;
  if (!options.tlog.empty()) {
    autopilot.emplace(options.mavlink_output);
    tlog.emplace(options.tlog);
  }
  const auto to_tlog = [&](std::int64_t t_us, std::span<const std::uint8_t> frame) {
    tlog->write(t_us, frame);
    run.mavlink_sent.add(frame);
  };

  const Pipeline* pipeline_ptr = nullptr;
  std::optional<TravelDirectionEstimate> travel_direction;
  std::optional<GyroBiasEstimate> gyro_bias;
  std::int64_t slices_binned = 0;
  Pipeline pipeline(config, camera, [&](const SliceResult& r) {
    TraceRow row = TraceRow::from(r);
    if (r.travel_direction) travel_direction = r.travel_direction;
    if (r.gyro_bias) gyro_bias = r.gyro_bias;
    slices_binned += r.binning == 2 ? 1 : 0;
    const TruthCursor::Reading gt = truth.at(row.t_us);
    row.gt_m = gt.altitude;
    metrics.add(row, gt.altitude, gt.phase);
    plot.add(row);
    if (trace_csv) trace_csv->write(row);
    if (const auto estimate = autopilot ? autopilot_estimate(r) : std::nullopt) {
      autopilot->publish(*estimate, to_tlog);
    }
    ++slices;
    trailing_without_altitude = r.altitude_m ? 0 : trailing_without_altitude + 1;
    if (video && pipeline_ptr != nullptr) {
      write_flow_frame(options.video_dir / flow_frame_name(static_cast<std::size_t>(slices)),
                       pipeline_ptr->edge_image(), pipeline_ptr->flow(), pipeline_ptr->kept(), r);
    }
    if (options.keep_trace) run.trace.push_back(std::move(row));
  });
  pipeline_ptr = &pipeline;
  SensorFeed<ImuSample> imu(sensors.imu);
  SensorFeed<TelemetrySample> telemetry(sensors.telemetry);
  std::int64_t from = 0;  // where the sensors are kept from: set by the first event
  const auto feed_sensors = [&](std::int64_t t) {
    imu.until(from, t, [&](std::span<const ImuSample> s) { pipeline.push_imu(s); });
    telemetry.until(from, t, [&](std::span<const TelemetrySample> s) { pipeline.push_telemetry(s); });
  };

  EventBuffer batch;
  std::int64_t count = 0, newest = 0;
  while (events.read(batch)) {
    if (batch.empty()) continue;
    if (count == 0) from = plus(batch.front().t, -sensor_lookahead_us);
    count += static_cast<std::int64_t>(batch.size());
    newest = batch.back().t;
    feed_sensors(plus(newest, sensor_lookahead_us));
    pipeline.push_events(batch);
    if (options.progress) options.progress(count, newest);
  }
  if (count > 0) feed_sensors(plus(newest, longest_window_us + sensor_lookahead_us));
  pipeline.finish();
  // A log cut short runs with honest coverage, but the user must hear why the end has none.
  if (const auto end = telemetry.last_t();
      count > 0 && end && *end < plus(newest, -config.sensors.max_telemetry_gap_us)) {
    char line[256];
    std::snprintf(line, sizeof line,
                  "the telemetry ends at %lld us, %.1f s before the last event: the last %lld slices have no altitude",
                  static_cast<long long>(*end), static_cast<double>(newest - *end) * 1e-6,
                  static_cast<long long>(trailing_without_altitude));
    run.telemetry_warnings.emplace_back(line);
  }
  run.config = pipeline.config();
  run.metrics = metrics.result();
  run.metrics.travel_direction = travel_direction;
  run.metrics.gyro_bias = gyro_bias;
  run.metrics.slices_binned = slices_binned;
  run.plot_rows = plot.rows();
  if (trace_csv) trace_csv->close();
  if (tlog) {
    tlog->commit();
    run.mavlink_frames = tlog->frames();
    run.mavlink_estimates = autopilot->estimates();
    run.mavlink_tilted = autopilot->tilted();
  }
  return run;
}

FlightRun run_flight(const CameraModel& camera, EventSource& events, const FlightLogs& logs,
                     const PipelineConfig& config, const FlightRunOptions& options) {
  SampleViewSource<ImuSample> imu(logs.imu);
  SampleViewSource<TelemetrySample> telemetry(logs.telemetry);
  SampleViewSource<GroundTruthSample> truth(logs.truth);
  return run_flight(camera, events, FlightSensors{imu, telemetry, logs.truth.empty() ? nullptr : &truth}, config,
                    options);
}

void write_run_outputs(const FlightRun& run, const RunOutputs& outputs) {
  if (!outputs.report.empty()) {
    AtomicOutputFile f(outputs.report);
    auto settings = nlohmann::ordered_json::parse(settings_json(run.config));
    if (outputs.clock) {
      settings["clock"] = {{"offset_us", outputs.clock->offset_us},   {"correlation", outputs.clock->correlation},
                           {"quality", outputs.clock->quality},       {"anchor_us", outputs.clock->anchor_us},
                           {"drift_ppm", outputs.clock->drift_ppm},   {"drift_windows", outputs.clock->drift_windows},
                           {"drift_note", outputs.clock->drift_note}, {"method", "gps time, then gyro correlation"}};
    }
    if (!outputs.provenance_json.empty()) {
      const auto provenance = nlohmann::ordered_json::parse(outputs.provenance_json);
      for (const auto& [key, value] : provenance.items()) settings[key] = value;
    }
    f.write(report_json(run.metrics, settings.dump()));
    f.commit();
  }
  if (!outputs.plot.empty()) write_altitude_plot(outputs.plot, run.plot_rows, {}, outputs.plot_title);
}

std::optional<ReportClock> report_clock(const std::optional<ClockAlignment>& alignment) {
  if (!alignment) return std::nullopt;
  const ClockAlignment& a = *alignment;
  return ReportClock{a.offset_us, a.peak, a.quality, a.anchor_us, a.drift_ppm, a.drift_windows, a.drift_note};
}

PipelineConfig read_run_config(const std::filesystem::path& file, int threads) {
  PipelineConfig config = file.empty() ? PipelineConfig{} : read_pipeline_config(file);
  if (threads >= 1) {
    set_threads(config, threads);
    cv::setNumThreads(opencv_threads_for(threads));
  }
  return config;
}

FlightRun run_recorded_flight(RecordedFlight& flight, const PipelineConfig& config, FlightRunOptions options,
                              const FlightProgress& progress) {
  const SampleSpan& telemetry = flight.telemetry_span;
  const double span = static_cast<double>(telemetry.last_t - telemetry.first_t);
  if (progress) {
    options.progress = {};
    if (span > 0) {
      options.progress = [&](std::int64_t events, std::int64_t last_t) {
        progress(std::clamp(static_cast<double>(last_t - telemetry.first_t) / span, 0.0, 1.0), events);
      };
    }
  }
  FlightRun run = run_flight(flight.camera, *flight.events, flight.sensors(), config, options);
  const std::filesystem::path& log = flight.files.telemetry.empty() ? flight.files.ulog : flight.files.telemetry;
  for (const std::string& warning : run.telemetry_warnings) flight.warnings.emplace_back(log.string(), warning);
  return run;
}

}  // namespace evalt
