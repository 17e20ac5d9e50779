#include "run_inputs.hpp"

#include <thread>

#include "commands.hpp"
#include "evalt/core/error.hpp"
#include "evalt/pipeline/pipeline_config.hpp"

namespace evalt::app {

void add_run_input_options(CLI::App& cli, RunInputOptions& o) {
  cli.add_option("--flight", o.flight,
                 "flight folder (events.aedat4|csv|txt, imu.csv, telemetry.csv, rtk.csv, camera.yaml)");
  cli.add_option("--dataset", o.dataset,
                 "public dataset sequence (UZH-FPV, Event Camera Dataset, MVSEC): velocity and truth from its poses");
  cli.add_option("--events", o.files.events, "event recording (AEDAT 2-4, Prophesee RAW or DAT, ROS bag, CSV or TXT)");
  cli.add_option("--imu", o.files.imu, "IMU CSV (default: the AEDAT4 file's imu stream)");
  cli.add_option("--telemetry", o.files.telemetry, "telemetry CSV");
  cli.add_option("--rtk", o.files.truth, "ground truth CSV");
  cli.add_option("--ulog", o.files.ulog,
                 "PX4 log (.ulg): the telemetry, and the truth and IMU where no other file gives them");
  cli.add_option("--camera", o.files.camera, "camera YAML or Kalibr camchain YAML");
  cli.add_option("--tilt-deg", o.tilt_deg,
                 "the camera's downward tilt below the body x axis, degrees (overrides the camera file's)");
  cli.add_option("--config", o.files.config, "pipeline config YAML (default: the thesis' values)");
  cli.add_option("--time-offset-us", o.time_offset_us, "added to the IMU, telemetry and RTK timestamps")
      ->capture_default_str();
  cli.add_option("--time-offset", o.time_offset,
                 "auto: with --ulog, find the offset from GPS time and the camera's gyro against the autopilot's");
  cli.add_flag("--salvage", o.salvage,
               "binary recordings: run on what is whole of a truncated or damaged file (a warning says how much)");
  cli.add_option("--io-threads", o.io_threads,
                 "threads decoding AEDAT4 or CSV/TXT events ahead of the pipeline (1: none, the reading thread decodes)")
      ->capture_default_str();
  add_topic_options(cli, o.topics, false);
  add_dataset_options(cli, o.datasets, true);
}

namespace {

/// The decoding threads beside the pipeline that `config` (or `threads`, when at least 1) runs.
int shared_io_threads(int io_threads, int threads, const std::filesystem::path& config) {
  if (io_threads <= 1) return 1;  // then the config is read once, after the flight, as before
  const int pipeline =
      threads >= 1 ? threads : threads_of(config.empty() ? PipelineConfig{} : read_pipeline_config(config));
  return io_threads_beside(io_threads, pipeline, std::thread::hardware_concurrency());
}

/// A dataset's run takes the camera and the config from the options, the rest from the folder.
void check_dataset_alone(const RunInputOptions& o, const CLI::App& cli) {
  for (const char* name : {"--flight", "--events", "--imu", "--telemetry", "--rtk", "--ulog", "--tilt-deg",
                           "--time-offset-us", "--time-offset", "--events-topic", "--pose-topic", "--imu-topic"}) {
    if (cli.count(name) > 0) throw ConfigError(std::string(name) + " is not for --dataset: the sequence gives it");
  }
  if (o.salvage) throw ConfigError("--salvage is for binary recordings, not for a dataset's text or HDF5 files");
}

}  // namespace

std::vector<std::filesystem::path> run_input_files(const RunInputOptions& o) {
  if (o.dataset.empty()) return flight_inputs(resolve_flight_files(o.flight, o.files), o.flight);
  const DatasetFiles d = find_dataset_files(o.dataset);
  std::vector<std::filesystem::path> inputs{d.events, d.imu, d.ground_truth, d.calibration, o.files.camera,
                                            o.files.config};
  std::erase_if(inputs, [](const auto& p) { return p.empty(); });
  return inputs;
}

RunInputs open_run_inputs(const RunInputOptions& o, const CLI::App& cli, int threads, std::string& salvaged) {
  RunInputs in;
  check_range("--io-threads", o.io_threads, 1, 64);
  if (!o.dataset.empty()) {
    check_dataset_alone(o, cli);
    DatasetOptions options = dataset_options(o.datasets, cli, o.files.camera);
    options.events.io_threads = shared_io_threads(o.io_threads, threads, o.files.config);
    DatasetFlight d = read_dataset(o.dataset, options);
    in.provenance = d.provenance;
    in.flight = std::move(d.flight);
    in.files = in.flight.files;
    in.files.config = o.files.config;
    return in;
  }
  if (any_dataset_option(cli) || cli.count("--width") > 0 || cli.count("--height") > 0)
    throw ConfigError("--layout, --ground-z and the other dataset options are for --dataset");
  const bool tilted = cli.count("--tilt-deg") > 0;
  if (tilted) check_range("--tilt-deg", o.tilt_deg, -90, 90);
  if (!o.time_offset.empty() && o.time_offset != "auto")
    throw ConfigError("--time-offset takes 'auto' (give a number with --time-offset-us)");
  if (!o.time_offset.empty() && cli.count("--time-offset-us") > 0)
    throw ConfigError("give --time-offset auto or --time-offset-us, not both");
  in.files = resolve_flight_files(o.flight, o.files);
  const bool bag_imu = in.files.ulog.empty() && cli.count("--imu-topic") > 0;  // else the PX4 log's
  in.flight = read_flight(
      in.files, {.time_offset_us = o.time_offset_us,
                 .auto_time_offset = o.time_offset == "auto",
                 .events = {.salvage = o.salvage, .on_salvaged = [&](const std::string& s) { salvaged = s; },
                            .events_topic = o.topics.events, .imu_topic = bag_imu ? o.ulog.mapping.imu_topic : "",
                            .pose_topic = o.topics.pose,
                            .io_threads = shared_io_threads(o.io_threads, threads, in.files.config)},
                 .tilt_deg = tilted ? std::optional(o.tilt_deg) : std::nullopt,
                 .ulog = ulog_mapping(o.ulog, cli, !in.files.ulog.empty())});
  return in;
}

}  // namespace evalt::app
