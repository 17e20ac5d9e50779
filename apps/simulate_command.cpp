// `evalt simulate --out DIR`: a simulated flight folder with ground truth, or a UZH-FPV sequence.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include <opencv2/core/utility.hpp>

#include "commands.hpp"
#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/io/datasets/uzh_fpv_writer.hpp"
#include "evalt/io/flights/flight_folder.hpp"
#include "evalt/io/logs/ulog_writer.hpp"
#include "evalt/sim/flight_simulator.hpp"
#include "simulate_options.hpp"

namespace evalt::app {

Command add_simulate_command(CLI::App& app) {
  struct Options {
    SimulateOptions flight;
    std::string out;
    bool px4_log = false;
    Px4LogOptions px4;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli = app.add_subcommand(
      "simulate", "Simulate an event-camera flight with ground truth into a flight folder or a UZH-FPV sequence");
  cli->add_option("--out", o->out, "the folder to write: a flight folder, or a UZH-FPV sequence")->required();
  add_simulate_options(*cli, o->flight);
  cli->add_flag("--px4-log", o->px4_log,
                "also write flight.ulg, a PX4 log of the telemetry, IMU and RTK truth on the autopilot's clock, and "
                "the camera's IMU into the AEDAT4 file (the real way: two recorders, two clocks)");
  cli->add_option("--px4-boot-us", o->px4.boot_us, "the autopilot's clock at the flight's start, us")
      ->capture_default_str();
  cli->add_option("--px4-drift-ppm", o->px4.drift_ppm, "how much faster the autopilot's clock runs, ppm")
      ->capture_default_str();
  cli->add_option("--gps-time-error-us", o->px4.gps_time_error_us, "the log's GPS time minus the camera's clock, us")
      ->capture_default_str();
  cli->footer(
      "Examples:\n  evalt simulate --out flight/\n"
      "  evalt simulate --out landing/ --scenario landing --lux 50 --sensitivity high --seed 7\n"
      "  evalt simulate --out px4-flight/ --scenario turn --px4-log --px4-drift-ppm 20 --wind-n 5 --gust 1.5\n"
      "  evalt simulate --out quad_davis_with_gt/ --scenario quad --width 346 --height 260 --format uzh-fpv\n"
      "  evalt simulate --out flight/ --duration 10 --threads 4\n");
  return {cli, [o, cli] {
            const sim::FlightSimulatorConfig c = simulator_config(o->flight, *cli);
            if (o->flight.threads > 0) cv::setNumThreads(o->flight.threads);  // the simulator's pool
            const std::string& scenario = o->flight.scenario;
            sim::FlightSimulator simulator(c);
            const bool tty = stderr_is_terminal();
            FlightFolderOptions folder;
            folder.format = o->flight.format == "csv" ? FlightEventFormat::csv : FlightEventFormat::aedat4;
            folder.source = "evalt-simulator";
            folder.after_batch = [&] {
              if (tty) std::fprintf(stderr, "\rsimulating %s: %5.1f %%", scenario.c_str(), 100 * simulator.progress());
            };
            if (o->px4_log) {
              if (o->flight.format != "aedat4")
                throw ConfigError("--px4-log writes the camera's IMU into AEDAT4 events");
              check_range("--px4-boot-us", static_cast<double>(o->px4.boot_us), 0, 1e15);
              check_range("--px4-drift-ppm", o->px4.drift_ppm, -1000, 1000);
              check_range("--gps-time-error-us", static_cast<double>(o->px4.gps_time_error_us), -1e9, 1e9);
              folder.imu_in_events = true;
            }
            namespace fs = std::filesystem;
            std::error_code ec;
            if (fs::is_directory(o->out, ec)) {  // else it is made, and nothing in it can be the texture
              check_outputs(simulate_outputs(o->out, o->flight.format, o->px4_log),
                            std::vector<fs::path>{o->flight.texture});
            }
            if (o->flight.format == "uzh-fpv") {
              // A dataset's sequence: the IMU and a motion-capture rate's poses, no telemetry.
              const UzhFpvWriterOptions uzh{.after_batch = folder.after_batch};
              write_uzh_fpv_folder(o->out, simulator.camera(), simulator, simulator.logs().imu,
                                   simulator.poses_zup(uzh.pose_rate_hz), uzh);
            } else {
              write_flight_folder(o->out, simulator.camera(), simulator, simulator.logs(), folder);
            }
            if (o->px4_log) write_px4_log(std::filesystem::path(o->out) / "flight.ulg", simulator.logs(), o->px4);
            if (tty) std::fprintf(stderr, "\n");
            const sim::SimulationSummary s = simulator.summary();
            std::printf(
                "simulated %s: %.1f s of flight, %lld events (%.2f MEPS mean), %lld images (%lld rendered), %.1f s "
                "wall (%.2f simulated s per wall s) into %s\n",
                scenario.c_str(), s.simulated_s, static_cast<long long>(s.events),
                static_cast<double>(s.events) / s.simulated_s * 1e-6, static_cast<long long>(s.steps),
                static_cast<long long>(s.renders), s.wall_s, s.simulated_s / s.wall_s, o->out.c_str());
          }};
}

}  // namespace evalt::app
