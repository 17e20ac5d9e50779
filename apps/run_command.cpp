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
#include "mavlink_options.hpp"
#include "run_inputs.hpp"
#include "shedding_option.hpp"

namespace evalt::app {

Command add_run_command(CLI::App& app) {
  struct Options {
    RunInputOptions input;
    std::filesystem::path out, report, plot, video, tlog;
    std::string max_events;
    int threads = 0;  // 0: as the config says
    double min_gt_m = 1.0;
    MavlinkOutputOptions mavlink;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli =
      app.add_subcommand("run", "Estimate altitude over a recorded flight and compare it with ground truth");
  add_run_input_options(*cli, o->input);
  cli->add_option("--out", o->out, "trace CSV to write");
  cli->add_option("--report", o->report, "report JSON to write");
  cli->add_option("--plot", o->plot, "altitude plot PNG to write");
  cli->add_option("--video", o->video, "folder for one PNG per slice: edge image and flow vectors");
  cli->add_option(
         "--threads", o->threads,
         "threads (1: sequential; 2: accumulation beside flow; 3+: also FAST beside LK; 0: as the config says)")
      ->capture_default_str();
  cli->add_option("--min-gt", o->min_gt_m, "errors only where the truth is at least this, metres")
      ->capture_default_str();
  cli->add_option("--tlog", o->tlog,
                  "MAVLink telemetry log (.tlog) to write: the messages the run would have sent the autopilot");
  add_mavlink_output_options(*cli, o->mavlink);
  add_shedding_option(*cli, o->max_events);
  add_ulog_options(*cli, o->input.ulog);
  cli->footer(
      "Examples:\n  evalt run --flight flight/ --out trace.csv --plot altitude.png\n"
      "  evalt run --events dv.aedat4 --ulog log.ulg --camera camchain.yaml --time-offset auto\n"
      "  evalt run --flight flight/ --report report.json --tlog estimates.tlog --mavlink-messages both\n"
      "  evalt run --events flight.bag --imu-topic /dvs/imu --telemetry telemetry.csv --camera camera.yaml\n"
      "  evalt run --dataset indoor_45_2_davis_with_gt/ --out trace.csv --report report.json\n"
      "  evalt run --flight flight/ --max-events-per-slice 500000 --out trace.csv\n");
  return {
      cli, [o, cli] {
        check_range("--threads", o->threads, 0, 64);
        check_range("--min-gt", o->min_gt_m, 0, 1e5);
        const mavlink::AltitudeOutputConfig mavlink_output = mavlink_output_config(o->mavlink, *cli, !o->tlog.empty());
        // Before the run, not after it; none may be another or one the run reads.
        check_outputs(std::vector{o->out, o->report, o->plot, o->tlog}, run_input_files(o->input));
        const bool tty = stderr_is_terminal();
        std::string salvaged;  // told once the run has succeeded: an error after it must stay the only line
        RunInputs in = open_run_inputs(o->input, *cli, o->threads, salvaged);
        PipelineConfig config = read_run_config(in.files.config, o->threads);
        apply_shedding_option(config, o->max_events);
        const auto progress = [](double done, std::int64_t events) {
          std::fprintf(stderr, "\rrun: %5.1f %% of the flight, %lld events", 100 * done,
                       static_cast<long long>(events));
        };
        const FlightRunOptions options{.video_dir = o->video, .trace_csv = o->out, .keep_trace = false,
                                       .min_gt_m = o->min_gt_m, .tlog = o->tlog, .mavlink_output = mavlink_output};
        const FlightRun run =
            run_recorded_flight(in.flight, config, options, tty ? FlightProgress(progress) : FlightProgress{});
        if (tty) std::fprintf(stderr, "\n");
        const RecordedFlight& flight = in.flight;
        write_run_outputs(run, {o->report, o->plot, "evalt run: " + in.files.events.string(), report_clock(flight.clock),
                                in.provenance ? provenance_json(*in.provenance) : std::string{}});
        if (flight.clock) std::fputs(clock_alignment_text(*flight.clock).c_str(), stdout);
        if (in.provenance) std::fputs(provenance_text(*in.provenance).c_str(), stdout);
        std::fputs(summary_text(run.metrics).c_str(), stdout);
        if (!o->tlog.empty()) print_mavlink_run(run, o->tlog);
        for (const auto& [file, message] : flight.warnings) warn(file, message);
        if (!salvaged.empty()) warn(in.files.events.string(), salvaged);
      }};
}

}  // namespace evalt::app
