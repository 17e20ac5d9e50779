// `evalt live`: the pipeline against an autopilot over MAVLink, the events from a camera's
// network stream or replayed from a file at their pace.
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core/utility.hpp>
#include <signal.h>

#include "commands.hpp"
#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/evaluation/live_run.hpp"
#include "evalt/io/aedat4_stream.hpp"
#include "evalt/io/camera_yaml.hpp"
#include "evalt/io/event_file.hpp"
#include "evalt/io/flight_folder.hpp"
#include "mavlink_options.hpp"

namespace evalt::app {
namespace {

std::atomic<bool> stop_requested{false};
struct sigaction previous_int {
}, previous_term{};

// The first signal asks the run to stop; the handler before it (the one that removes partial
// outputs and exits) takes a second one. Only async-signal-safe calls here.
extern "C" void request_stop(int signal) {
  stop_requested.store(true);
  sigaction(signal, signal == SIGINT ? &previous_int : &previous_term, nullptr);
}

void stop_on_signal(int signal, struct sigaction& previous) {
  struct sigaction now {};
  sigaction(signal, nullptr, &now);
  if (now.sa_handler == SIG_IGN) return;  // started ignoring it: keep ignoring it
  struct sigaction ask {};
  ask.sa_handler = request_stop;
  sigemptyset(&ask.sa_mask);
  sigaction(signal, &ask, &previous);
}

}  // namespace

Command add_live_command(CLI::App& app) {
  struct Options {
    std::filesystem::path flight, events, camera, config, out, tlog;
    std::string mavlink;
    bool announce_replay_clock = false;
    double speed = 1, sync_timeout_s = 10;
    MavlinkOutputOptions output;
    int threads = 0;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli = app.add_subcommand(
      "live",
      "Run live against an autopilot over MAVLink: events from a camera's DV network stream or replayed at "
      "their pace, telemetry and IMU in, the altitude out");
  cli->add_option("--flight", o->flight, "flight folder: its events, camera and config (its CSVs are not used)");
  cli->add_option("--events", o->events,
                  "event file (AEDAT4, CSV or TXT), or a camera's DV network stream: tcp:HOST:PORT or unix:PATH");
  cli->add_option("--camera", o->camera, "camera YAML or Kalibr camchain YAML");
  cli->add_option("--config", o->config, "pipeline config YAML");
  cli->add_option("--mavlink", o->mavlink, "the autopilot: udp:HOST:PORT (send there) or udpin:PORT (listen)")
      ->required();
  cli->add_option("--speed", o->speed, "replay at this many times the events' pace")->capture_default_str();
  cli->add_option("--sync-timeout-s", o->sync_timeout_s, "give up when the autopilot does not answer TIMESYNC")
      ->capture_default_str();
  cli->add_flag("--announce-replay-clock", o->announce_replay_clock,
                "send SYSTEM_TIME with the replay's clock once a second, for a simulated autopilot playing the same "
                "flight (not for a real one: one without GPS may take its date from it)");
  cli->add_option("--out", o->out, "trace CSV to write");
  cli->add_option("--tlog", o->tlog, "MAVLink telemetry log (.tlog) of everything sent");
  add_mavlink_output_options(*cli, o->output);
  cli->add_option("--threads", o->threads, "as for run")->capture_default_str();
  return {cli, [o] {
            check_range("--speed", o->speed, 1e-3, 100);
            check_range("--sync-timeout-s", o->sync_timeout_s, 0.1, 3600);
            check_range("--threads", o->threads, 0, 64);
            const mavlink::AltitudeOutputConfig output = mavlink_output_config(o->output);
            FlightFiles files;
            if (!o->flight.empty()) files = find_flight_files(o->flight);
            if (!o->events.empty()) files.events = o->events;
            if (!o->camera.empty()) files.camera = o->camera;
            if (!o->config.empty()) files.config = o->config;
            if (files.events.empty() || files.camera.empty())
              throw ConfigError("live needs the events and the camera: --flight DIR, or --events and --camera");
            for (const auto* out : {&o->out, &o->tlog}) {
              if (!out->empty()) check_output_path(*out);
            }
            const CameraModel camera = read_camera_yaml(files.camera);
            PipelineConfig config = files.config.empty() ? PipelineConfig{} : read_pipeline_config(files.config);
            if (o->threads >= 1) {
              set_threads(config, o->threads);
              cv::setNumThreads(opencv_threads_for(o->threads));
            }
            const bool from_network = Aedat4NetworkSource::is_address(files.events.string());
            if (from_network && o->speed != 1)
              throw ConfigError("--speed is for a replayed file: a network stream plays at its own pace");
            std::optional<Aedat4NetworkSource> stream;
            std::optional<EventFileReader> file;
            if (from_network) {
              // Connects once the autopilot answers; the stream must be the camera file's sensor.
              stream.emplace(files.events.string(), Aedat4NetworkSourceConfig{.resolution = camera.resolution});
            } else {
              file.emplace(files.events);
            }
            mavlink::UdpLink link(o->mavlink);
            // Stopping is how a live run ends: finish, write the outputs, print the summary.
            stop_on_signal(SIGINT, previous_int);
            stop_on_signal(SIGTERM, previous_term);
            LiveRunOptions options{.speed = o->speed,
                                   .output = output,
                                   .trace_csv = o->out,
                                   .tlog = o->tlog,
                                   .announce_replay_clock = o->announce_replay_clock,
                                   .sync_timeout_s = o->sync_timeout_s,
                                   .stop = &stop_requested};
            const LiveRunSummary s = stream ? run_live(camera, *stream, link, config, options)
                                            : run_live(camera, *file, link, config, options);
            std::printf("live       %lld events, %lld slices, %lld estimates sent to %s (%.1f per s) over %.2f s%s\n",
                        static_cast<long long>(s.events), static_cast<long long>(s.slices),
                        static_cast<long long>(s.estimates), link.address().c_str(), s.estimates_per_s, s.wall_s,
                        s.stopped ? ", stopped by a signal" : "");
            std::printf(
                "latency    p50 %.2f ms, p99 %.2f ms, max %.2f ms from a slice's end to its estimate on the "
                "wire; less the slice's processing p50 %.2f ms, p99 %.2f ms\n",
                s.latency_p50_ms, s.latency_p99_ms, s.latency_max_ms, s.beyond_processing_p50_ms,
                s.beyond_processing_p99_ms);
            std::printf(
                "autopilot  %lld frames in (%lld bad checksums), %lld IMU and %lld telemetry samples (%lld "
                "dropped), clock offset %.3f ms (round trip %.0f us); %lld frames out (%lld failed)\n",
                static_cast<long long>(s.frames_received), static_cast<long long>(s.bad_checksums),
                static_cast<long long>(s.imu_samples), static_cast<long long>(s.telemetry_samples),
                static_cast<long long>(s.samples_dropped), static_cast<double>(s.clock_offset_ns) * 1e-6,
                static_cast<double>(s.clock_round_trip_ns) * 1e-3, static_cast<long long>(s.frames_sent),
                static_cast<long long>(s.send_failures));
            // One or two at the ends of a flight are normal (the logs end with the events).
            if (s.slices_without_sensors > std::max<std::int64_t>(2, s.slices / 50)) {
              warn(link.address(), std::to_string(s.slices_without_sensors) + " of " + std::to_string(s.slices) +
                                       " slices had no IMU or telemetry from the autopilot (does it stream "
                                       "HIGHRES_IMU, ATTITUDE and VFR_HUD?)");
            }
          }};
}

}  // namespace evalt::app
