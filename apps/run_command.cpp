// `evalt run`: the pipeline over a recorded flight, its error against ground truth.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/evaluation/flight_run.hpp"
#include "evalt/evaluation/report.hpp"
#include "evalt/io/flights/flight_folder.hpp"
#include "mavlink_options.hpp"
#include "topic_options.hpp"
#include "ulog_options.hpp"

namespace evalt::app {

Command add_run_command(CLI::App& app) {
  struct Options {
    std::string flight, time_offset;
    FlightFiles files;  // given one by one: these win over the folder's
    std::filesystem::path out, report, plot, video, tlog;
    int threads = 0;  // 0: as the config says
    std::int64_t time_offset_us = 0;
    double min_gt_m = 1.0, tilt_deg = 0;
    bool salvage = false;
    UlogOptions ulog;
    MavlinkOutputOptions mavlink;
    TopicOptions topics;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli =
      app.add_subcommand("run", "Estimate altitude over a recorded flight and compare it with ground truth");
  cli->add_option("--flight", o->flight,
                  "flight folder (events.aedat4|csv|txt, imu.csv, telemetry.csv, rtk.csv, camera.yaml)");
  cli->add_option("--events", o->files.events, "event recording (AEDAT 2-4, Prophesee RAW or DAT, ROS bag, CSV or TXT)");
  cli->add_option("--imu", o->files.imu, "IMU CSV (default: the AEDAT4 file's imu stream)");
  cli->add_option("--telemetry", o->files.telemetry, "telemetry CSV");
  cli->add_option("--rtk", o->files.truth, "ground truth CSV");
  cli->add_option("--ulog", o->files.ulog,
                  "PX4 log (.ulg): the telemetry, and the truth and IMU where no other file gives them");
  cli->add_option("--camera", o->files.camera, "camera YAML or Kalibr camchain YAML");
  cli->add_option("--tilt-deg", o->tilt_deg,
                  "the camera's downward tilt below the body x axis, degrees (overrides the camera file's)");
  cli->add_option("--config", o->files.config, "pipeline config YAML (default: the thesis' values)");
  cli->add_option("--out", o->out, "trace CSV to write");
  cli->add_option("--report", o->report, "report JSON to write");
  cli->add_option("--plot", o->plot, "altitude plot PNG to write");
  cli->add_option("--video", o->video, "folder for one PNG per slice: edge image and flow vectors");
  cli->add_option(
         "--threads", o->threads,
         "threads (1: sequential; 2: accumulation beside flow; 3+: also FAST beside LK; 0: as the config says)")
      ->capture_default_str();
  cli->add_option("--time-offset-us", o->time_offset_us, "added to the IMU, telemetry and RTK timestamps")
      ->capture_default_str();
  cli->add_option("--time-offset", o->time_offset,
                  "auto: with --ulog, find the offset from GPS time and the camera's gyro against the autopilot's");
  cli->add_flag("--salvage", o->salvage,
                "binary recordings: run on what is whole of a truncated or damaged file (a warning says how much)");
  add_topic_options(*cli, o->topics, false);
  cli->add_option("--min-gt", o->min_gt_m, "errors only where the truth is at least this, metres")
      ->capture_default_str();
  cli->add_option("--tlog", o->tlog,
                  "MAVLink telemetry log (.tlog) to write: the messages the run would have sent the autopilot");
  add_mavlink_output_options(*cli, o->mavlink);
  add_ulog_options(*cli, o->ulog);
  cli->footer(
      "Examples:\n  evalt run --flight flight/ --out trace.csv --plot altitude.png\n"
      "  evalt run --events dv.aedat4 --ulog log.ulg --camera camchain.yaml --time-offset auto\n"
      "  evalt run --flight flight/ --report report.json --tlog estimates.tlog --mavlink-messages both\n"
      "  evalt run --events flight.bag --imu-topic /dvs/imu --telemetry telemetry.csv --camera camera.yaml\n");
  return {
      cli, [o, cli] {
        check_range("--threads", o->threads, 0, 64);
        const bool tilted = cli->count("--tilt-deg") > 0;
        if (tilted) check_range("--tilt-deg", o->tilt_deg, -90, 90);
        if (!o->time_offset.empty() && o->time_offset != "auto")
          throw ConfigError("--time-offset takes 'auto' (give a number with --time-offset-us)");
        if (!o->time_offset.empty() && cli->count("--time-offset-us") > 0)
          throw ConfigError("give --time-offset auto or --time-offset-us, not both");
        check_range("--min-gt", o->min_gt_m, 0, 1e5);
        const mavlink::AltitudeOutputConfig mavlink_output = mavlink_output_config(o->mavlink, *cli, !o->tlog.empty());
        const FlightFiles files = resolve_flight_files(o->flight, o->files);
        // Before the run, not after it; none may be another or one the run reads.
        check_outputs(std::vector{o->out, o->report, o->plot, o->tlog}, flight_inputs(files, o->flight));
        const bool tty = stderr_is_terminal();
        std::string salvaged;  // told once the run has succeeded: an error after it must stay the only line
        const bool bag_imu = files.ulog.empty() && cli->count("--imu-topic") > 0;  // else the PX4 log's
        const std::string bag_imu_topic = bag_imu ? o->ulog.mapping.imu_topic : "";
        RecordedFlight flight = read_flight(
            files, {.time_offset_us = o->time_offset_us,
                    .auto_time_offset = o->time_offset == "auto",
                    .events = {.salvage = o->salvage, .on_salvaged = [&](const std::string& s) { salvaged = s; },
                               .events_topic = o->topics.events, .imu_topic = bag_imu_topic, .pose_topic = o->topics.pose},
                    .tilt_deg = tilted ? std::optional(o->tilt_deg) : std::nullopt,
                    .ulog = ulog_mapping(o->ulog, *cli, !files.ulog.empty())});
        const PipelineConfig config = read_run_config(files.config, o->threads);
        const auto progress = [](double done, std::int64_t events) {
          std::fprintf(stderr, "\rrun: %5.1f %% of the flight, %lld events", 100 * done,
                       static_cast<long long>(events));
        };
        const FlightRunOptions options{.video_dir = o->video, .trace_csv = o->out, .keep_trace = false,
                                       .min_gt_m = o->min_gt_m, .tlog = o->tlog, .mavlink_output = mavlink_output};
        const FlightRun run =
            run_recorded_flight(flight, config, options, tty ? FlightProgress(progress) : FlightProgress{});
        if (tty) std::fprintf(stderr, "\n");
        write_run_outputs(run, {o->report, o->plot, "evalt run: " + files.events.string(), report_clock(flight.clock)});
        if (flight.clock) std::fputs(clock_alignment_text(*flight.clock).c_str(), stdout);
        std::fputs(summary_text(run.metrics).c_str(), stdout);
        if (!o->tlog.empty()) print_mavlink_run(run, o->tlog);
        for (const auto& [file, message] : flight.warnings) warn(file, message);
        if (!salvaged.empty()) warn(files.events.string(), salvaged);
      }};
}

}  // namespace evalt::app
