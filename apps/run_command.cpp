#include "run_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/geometry/camera_model.hpp"
#include "evalt/io/event_file.hpp"
#include "evalt/io/sample_csv.hpp"
#include "evalt/pipeline/evaluation.hpp"
#include "evalt/pipeline/pipeline.hpp"

namespace evalt::app {
namespace fs = std::filesystem;

namespace {

/// The flight folder's files, or the ones given one by one (those win).
struct Inputs {
  fs::path events, imu, telemetry, rtk, camera, config;
};

Inputs resolve(const RunOptions& o) {
  Inputs in;
  if (!o.flight.empty()) {
    const fs::path d = o.flight;
    std::error_code ec;
    if (!fs::is_directory(d, ec)) throw InputError(o.flight, "not a flight folder (no such directory)");
    for (const char* name : {"events.aedat4", "events.csv", "events.txt"}) {
      if (fs::exists(d / name)) {
        in.events = d / name;
        break;
      }
    }
    if (in.events.empty()) throw InputError(o.flight, "flight folder has no events.aedat4, events.csv or events.txt");
    if (fs::exists(d / "imu.csv")) in.imu = d / "imu.csv";
    in.telemetry = d / "telemetry.csv";
    if (fs::exists(d / "rtk.csv")) in.rtk = d / "rtk.csv";
    in.camera = d / "camera.yaml";
    if (fs::exists(d / "config.yaml")) in.config = d / "config.yaml";
  }
  if (!o.events.empty()) in.events = o.events;
  if (!o.imu.empty()) in.imu = o.imu;
  if (!o.telemetry.empty()) in.telemetry = o.telemetry;
  if (!o.rtk.empty()) in.rtk = o.rtk;
  if (!o.camera.empty()) in.camera = o.camera;
  if (!o.config.empty()) in.config = o.config;
  if (in.events.empty()) throw ConfigError("give --flight DIR or --events FILE (see evalt run --help)");
  if (in.camera.empty()) throw ConfigError("give --camera FILE (or a flight folder with camera.yaml)");
  if (in.telemetry.empty()) throw ConfigError("give --telemetry FILE (or a flight folder with telemetry.csv)");
  return in;
}

template <class Sample>
void shift(std::vector<Sample>& samples, std::int64_t offset) {
  for (auto& s : samples) s.t += offset;
}

std::string frame_name(std::size_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "slice_%06zu.png", index);
  return buf;
}

/// The edge image with the kept flow vectors drawn from start to end, coloured by length from
/// green (short) to red (long), as the thesis' figure 4.7.
void write_flow_frame(const fs::path& path, const cv::Mat& edges, const FlowField& flow,
                      const std::vector<std::uint32_t>& kept, const SliceResult& r) {
  cv::Mat frame;
  cv::cvtColor(edges, frame, cv::COLOR_GRAY2BGR);
  const int scale = frame.cols < 480 ? 2 : 1;
  if (scale > 1) cv::resize(frame, frame, cv::Size(), scale, scale, cv::INTER_NEAREST);
  float longest = 1;
  for (const auto i : kept) longest = std::max(longest, flow.vectors[i].magnitude());
  for (const auto i : kept) {
    const FlowVector& v = flow.vectors[i];
    const float f = v.magnitude() / longest;
    const cv::Scalar colour(0, 255 * (1 - f), 255 * f);
    cv::arrowedLine(frame, v.start * scale, v.end * scale, colour, 1, cv::LINE_AA, 0, 0.2);
  }
  char text[160];
  char altitude[32] = "-";
  if (r.altitude_m) std::snprintf(altitude, sizeof altitude, "%.2f m", *r.altitude_m);
  std::snprintf(text, sizeof text, "%.3f s  %.0f ms  %zu vectors  %s", static_cast<double>(r.t_us) * 1e-6,
                static_cast<double>(r.window_us) * 1e-3, r.vectors, altitude);
  cv::putText(frame, text, {6, 16}, cv::FONT_HERSHEY_SIMPLEX, frame.cols < 500 ? 0.4 : 0.55, cv::Scalar(255, 255, 0), 1,
              cv::LINE_AA);
  std::vector<unsigned char> png;
  cv::imencode(".png", frame, png);
  AtomicOutputFile file(path);
  file.write({reinterpret_cast<const char*>(png.data()), png.size()});
  file.commit();
}

std::string settings_json(const PipelineConfig& c, const RunOptions& o) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "{\"adaptive_slicing\": %s, \"window_ms\": %.1f, \"derotation\": \"%s\", \"aggregation\": \"%s\", "
                "\"filter\": \"%s\", \"lk_window\": %d, \"lk_levels\": %d, \"pipelined\": %s, "
                "\"accumulate_beside_flow\": %s, \"threads\": %d}",
                c.adaptive_slicing ? "true" : "false", static_cast<double>(c.slicer.window_us) * 1e-3,
                std::string(to_string(c.derotation)).c_str(), std::string(to_string(c.altitude.aggregation)).c_str(),
                std::string(to_string(c.filter.mode)).c_str(), c.flow.tracker.window.width, c.flow.tracker.levels,
                c.flow.pipelined ? "true" : "false", c.accumulate_beside_flow ? "true" : "false", o.threads);
  return buf;
}

}  // namespace

void run(const RunOptions& o) {
  const Inputs in = resolve(o);
  const CameraModel camera = read_camera_yaml(in.camera);
  PipelineConfig config = in.config.empty() ? PipelineConfig{} : read_pipeline_config(in.config);
  if (o.threads < 0) throw ConfigError("--threads must be >= 0");
  if (o.threads >= 1) {
    set_threads(config, o.threads);
    cv::setNumThreads(opencv_threads_for(o.threads));
  }
  if (o.min_gt_m < 0) throw ConfigError("--min-gt must be >= 0");

  EventFileReader events(in.events, camera.resolution);
  if (events.is_aedat4() && events.resolution().width > 0 && events.resolution() != camera.resolution) {
    throw InputError(in.events.string(), "sensor is " + std::to_string(events.resolution().width) + "x" +
                                             std::to_string(events.resolution().height) + " but the camera YAML says " +
                                             std::to_string(camera.resolution.width) + "x" + std::to_string(camera.resolution.height));
  }
  std::vector<ImuSample> imu = in.imu.empty() ? events.imu() : read_imu_csv(in.imu);
  if (imu.empty()) throw InputError(in.imu.empty() ? in.events.string() : in.imu.string(), "no IMU samples (give --imu)");
  std::vector<TelemetrySample> telemetry = read_telemetry_csv(in.telemetry);
  if (telemetry.empty()) throw InputError(in.telemetry.string(), "no telemetry samples");
  std::vector<GroundTruthSample> truth;
  if (!in.rtk.empty()) truth = read_ground_truth_csv(in.rtk);
  shift(imu, o.time_offset_us);
  shift(telemetry, o.time_offset_us);

  std::vector<TraceRow> trace;
  if (!o.video.empty()) {
    std::error_code ec;
    fs::create_directories(o.video, ec);
    if (ec) throw InputError(o.video, "cannot create the video folder: " + ec.message());
  }
  const Pipeline* pipeline_ptr = nullptr;
  Pipeline pipeline(config, camera, [&](const SliceResult& r) {
    trace.push_back(TraceRow::from(r));
    if (!o.video.empty() && pipeline_ptr != nullptr) {
      write_flow_frame(fs::path(o.video) / frame_name(trace.size()), pipeline_ptr->edge_image(), pipeline_ptr->flow(),
                       pipeline_ptr->kept(), r);
    }
  });
  pipeline_ptr = &pipeline;
  pipeline.push_imu(imu);
  pipeline.push_telemetry(telemetry);

  const bool tty = isatty(fileno(stderr)) != 0;
  EventBuffer batch;
  std::int64_t first_t = std::numeric_limits<std::int64_t>::min(), last_t = 0, count = 0;
  const double span = static_cast<double>(telemetry.back().t - telemetry.front().t);
  while (events.read(batch)) {
    if (first_t == std::numeric_limits<std::int64_t>::min()) {
      first_t = batch.front().t;
      if (telemetry.back().t < first_t) {
        throw InputError(in.telemetry.string(), "telemetry ends at " + std::to_string(telemetry.back().t) +
                                                    " us, before the first event at " + std::to_string(first_t) +
                                                    " us: it does not cover the flight (wrong clock? see --time-offset-us)");
      }
    }
    last_t = batch.back().t;
    count += static_cast<std::int64_t>(batch.size());
    pipeline.push_events(batch);
    if (tty && span > 0) {
      std::fprintf(stderr, "\rrun: %5.1f %% of the flight, %lld events", 100.0 * std::clamp(static_cast<double>(last_t - telemetry.front().t) / span, 0.0, 1.0),
                   static_cast<long long>(count));
    }
  }
  if (tty) std::fprintf(stderr, "\n");
  if (count == 0) throw InputError(in.events.string(), "no events in the file");
  if (telemetry.front().t > last_t) {
    throw InputError(in.telemetry.string(), "telemetry starts at " + std::to_string(telemetry.front().t) +
                                                " us, after the last event at " + std::to_string(last_t) +
                                                " us: it does not cover the flight (wrong clock? see --time-offset-us)");
  }
  pipeline.finish();

  for (TraceRow& r : trace) r.gt_m = truth_at(truth, r.t_us, o.time_offset_us);
  const Metrics metrics = evaluate(trace, truth, o.min_gt_m, o.time_offset_us);
  if (!o.out.empty()) write_trace_csv(o.out, trace, !truth.empty());
  if (!o.report.empty()) {
    AtomicOutputFile f(o.report);
    f.write(report_json(metrics, settings_json(pipeline.config(), o)));
    f.commit();
  }
  if (!o.plot.empty()) {
    write_altitude_plot(o.plot, trace, truth, o.time_offset_us, "evalt run: " + in.events.string());
  }
  std::printf("%s", summary_text(metrics).c_str());
}

void eval(const EvalOptions& o) {
  const auto trace = read_trace_csv(o.trace);
  const auto truth = read_ground_truth_csv(o.rtk);
  if (truth.empty()) throw InputError(o.rtk, "no ground-truth samples");
  if (o.min_gt_m < 0) throw ConfigError("--min-gt must be >= 0");
  const Metrics m = evaluate(trace, truth, o.min_gt_m, o.time_offset_us);
  if (!o.report.empty()) {
    AtomicOutputFile f(o.report);
    f.write(report_json(m));
    f.commit();
  }
  std::printf("%s", summary_text(m).c_str());
}

}  // namespace evalt::app
