// `evalt live`: the pipeline against an autopilot over MAVLink, the events from a camera's
// network stream or replayed from a file at their pace.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <signal.h>

#include "commands.hpp"
#include "evalt/core/atomic_file.hpp"
#include "evalt/evaluation/live_run.hpp"
#include "evalt/io/flights/flight_folder.hpp"
#include "mavlink_options.hpp"
#include "shedding_option.hpp"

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
    std::filesystem::path flight, out, tlog;
    FlightFiles files;  // their events, camera and config win over the folder's
    std::string mavlink, max_events;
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
  cli->add_option("--events", o->files.events,
                  "event file (AEDAT4, CSV or TXT), or a camera's DV network stream: tcp:HOST:PORT or unix:PATH");
  cli->add_option("--camera", o->files.camera, "camera YAML or Kalibr camchain YAML");
  cli->add_option("--config", o->files.config, "pipeline config YAML");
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
  add_shedding_option(*cli, o->max_events);
  cli->footer(
      "Examples:\n  evalt live --events tcp:127.0.0.1:7777 --camera camchain.yaml --mavlink udpin:14540\n"
      "  evalt live --events dv.aedat4 --camera camchain.yaml --mavlink udpin:14540 --tlog sent.tlog\n"
      "  evalt live --flight flight/ --mavlink udp:127.0.0.1:14550 --announce-replay-clock --out trace.csv\n"
      "  evalt live --flight flight/ --mavlink udpin:14540 --max-events-per-slice auto\n");
  return {cli, [o] {
            check_range("--speed", o->speed, 1e-3, 100);
            check_range("--sync-timeout-s", o->sync_timeout_s, 0.1, 3600);
            check_range("--threads", o->threads, 0, 64);
            const mavlink::AltitudeOutputConfig output = mavlink_output_config(o->output);
            const FlightFiles files = live_flight_files(o->flight, o->files);
            check_outputs(std::vector{o->out, o->tlog}, flight_inputs(files, o->flight));
            LiveInputs inputs = open_live_inputs(files, o->threads, o->speed);
            apply_shedding_option(inputs.config, o->max_events);
            mavlink::UdpLink link(o->mavlink, output.system_id);
            // Stopping is how a live run ends: finish, write the outputs, print the summary.
            stop_on_signal(SIGINT, previous_int);
            stop_on_signal(SIGTERM, previous_term);
            const LiveRunSummary s = run_live(inputs, link,
                                              {.speed = o->speed,
                                               .output = output,
                                               .trace_csv = o->out,
                                               .tlog = o->tlog,
                                               .announce_replay_clock = o->announce_replay_clock,
                                               .sync_timeout_s = o->sync_timeout_s,
                                               .stop = &stop_requested});
            std::fputs(live_summary_text(s, link.address()).c_str(), stdout);
            for (const std::string& w : live_warnings(s)) warn(link.address(), w);
          }};
}

}  // namespace evalt::app
