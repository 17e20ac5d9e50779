// `evalt simulate --out DIR`: a simulated flight folder with ground truth.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>

#include "commands.hpp"
#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/io/flight_folder.hpp"
#include "evalt/io/ulog_writer.hpp"
#include "evalt/sim/flight_simulator.hpp"

namespace evalt::app {

Command add_simulate_command(CLI::App& app) {
  struct Options {
    sim::FlightSimulatorConfig sim;
    std::string out, scenario = "mission", sensitivity = "medium", format = "aedat4", texture,
                     interpolation = "hermite";
    int width = 640, height = 480;
    unsigned long long seed = 1;
    bool px4_log = false;
    Px4LogOptions px4;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli =
      app.add_subcommand("simulate", "Simulate an event-camera flight with ground truth into a flight folder");
  cli->add_option("--out", o->out, "flight folder to write")->required();
  cli->add_option("--scenario", o->scenario, "mission, cruise, turn, landing or rotation")->capture_default_str();
  cli->add_option("--duration", o->sim.duration_s, "seconds (default: the scenario's length)");
  cli->add_option("--start", o->sim.start_s,
                  "seconds into the scenario where the flight begins (in its bank, mid-descent, low)")
      ->capture_default_str();
  cli->add_option("--seed", o->seed, "random seed")->capture_default_str();
  cli->add_option("--width", o->width, "sensor width, pixels")->capture_default_str();
  cli->add_option("--height", o->height, "sensor height, pixels")->capture_default_str();
  cli->add_option("--efps", o->sim.efps, "readout frames per second (100..15000; 0: continuous)")
      ->capture_default_str();
  cli->add_option("--sensitivity", o->sensitivity, "very-low, low, medium, high, very-high")->capture_default_str();
  cli->add_option("--lux", o->sim.lux, "scene illumination (low light: ~50)")->capture_default_str();
  cli->add_option("--texture", o->texture, "ground texture image (tiled, mirrored)");
  cli->add_option("--texture-scale", o->sim.texture_metres_per_pixel, "metres per texture pixel")
      ->capture_default_str();
  cli->add_option("--buildings", o->sim.buildings, "box buildings beside the path")->capture_default_str();
  cli->add_option("--step-px", o->sim.max_step_px, "image motion between the images the event camera sees, px")
      ->capture_default_str();
  cli->add_option("--keyframe-px", o->sim.keyframe_px,
                  "image motion between rendered images (--step-px .. 64 --step-px; the others interpolated)")
      ->capture_default_str();
  cli->add_option("--interpolation", o->interpolation,
                  "how the images between renders are made: hermite (per pixel, in time) or warp (reprojected "
                  "over the ground; no buildings)")
      ->capture_default_str();
  cli->add_option("--band-stride", o->sim.band_stride,
                  "render a band of 16 rows whose own image moves slowly only every so many images, at most this many "
                  "(1..64; 1: every row of every image; not with --keyframe-px or --interpolation warp)")
      ->capture_default_str();
  cli->add_option("--distortion-k1", o->sim.distortion[0], "the lens' radial distortion k1 (barrel: negative)")
      ->capture_default_str();
  cli->add_option("--wind-n", o->sim.wind_ned[0], "steady wind towards north, m/s (the airspeed stays the air's)")
      ->capture_default_str();
  cli->add_option("--wind-e", o->sim.wind_ned[1], "steady wind towards east, m/s")->capture_default_str();
  cli->add_option("--gust", o->sim.gust_mps,
                  "horizontal gusts on top of the steady wind, m/s root-mean-square per component (Dryden spectrum)")
      ->capture_default_str();
  cli->add_option("--aoa-deg", o->sim.angle_of_attack_deg, "the airframe's angle of attack, degrees")
      ->capture_default_str();
  cli->add_option("--format", o->format, "events file: aedat4 or csv")->capture_default_str();
  cli->add_flag("--px4-log", o->px4_log,
                "also write flight.ulg, a PX4 log of the telemetry, IMU and RTK truth on the autopilot's clock, and "
                "the camera's IMU into the AEDAT4 file (the real way: two recorders, two clocks)");
  cli->add_option("--px4-boot-us", o->px4.boot_us, "the autopilot's clock at the flight's start, us")
      ->capture_default_str();
  cli->add_option("--px4-drift-ppm", o->px4.drift_ppm, "how much faster the autopilot's clock runs, ppm")
      ->capture_default_str();
  cli->add_option("--gps-time-error-us", o->px4.gps_time_error_us, "the log's GPS time minus the camera's clock, us")
      ->capture_default_str();
  return {cli, [o, cli] {
            if (cli->count("--duration") > 0) check_range("--duration", o->sim.duration_s, 1e-3, 1e5);
            check_range("--start", o->sim.start_s, 0, 3600);
            check_range("--distortion-k1", o->sim.distortion[0], -1, 1);
            check_range("--wind-n", o->sim.wind_ned[0], -50, 50);
            check_range("--wind-e", o->sim.wind_ned[1], -50, 50);
            check_range("--gust", o->sim.gust_mps, 0, 20);
            check_range("--aoa-deg", o->sim.angle_of_attack_deg, -15, 15);
            check_range("--width", o->width, 1, 32767);
            check_range("--height", o->height, 1, 32767);
            check_range("--lux", o->sim.lux, 1e-3, 1e6);
            check_range("--texture-scale", o->sim.texture_metres_per_pixel, 1e-4, 1e3);
            check_range("--buildings", o->sim.buildings, 0, 1000);
            check_range("--step-px", o->sim.max_step_px, 0.01, 4.0);
            if (cli->count("--keyframe-px") == 0) o->sim.keyframe_px = o->sim.max_step_px;
            check_range("--keyframe-px", o->sim.keyframe_px, o->sim.max_step_px, 64 * o->sim.max_step_px);
            check_range("--band-stride", o->sim.band_stride, 1, 64);
            sim::FlightSimulatorConfig c = o->sim;
            c.scenario = sim::parse_scenario(o->scenario);
            c.sensitivity = sim::parse_sensitivity(o->sensitivity);
            c.interpolation = sim::parse_interpolation(o->interpolation);
            c.resolution = {o->width, o->height};
            c.seed = o->seed;
            if (!o->texture.empty()) c.texture = o->texture;
            if (o->format != "aedat4" && o->format != "csv") {
              throw ConfigError("--format must be aedat4 or csv, got '" + o->format + "'");
            }
            if (c.efps != 0 && (c.efps < 100 || c.efps > 15000)) throw ConfigError("--efps must be 100..15000 (or 0)");

            sim::FlightSimulator simulator(c);
            const bool tty = stderr_is_terminal();
            FlightFolderOptions folder;
            folder.format = o->format == "csv" ? FlightEventFormat::csv : FlightEventFormat::aedat4;
            folder.source = "evalt-simulator";
            folder.after_batch = [&] {
              if (tty)
                std::fprintf(stderr, "\rsimulating %s: %5.1f %%", o->scenario.c_str(), 100 * simulator.progress());
            };
            if (o->px4_log) {
              if (o->format != "aedat4") throw ConfigError("--px4-log writes the camera's IMU into AEDAT4 events");
              check_range("--px4-boot-us", static_cast<double>(o->px4.boot_us), 0, 1e15);
              check_range("--px4-drift-ppm", o->px4.drift_ppm, -1000, 1000);
              check_range("--gps-time-error-us", static_cast<double>(o->px4.gps_time_error_us), -1e9, 1e9);
              std::error_code ec;
              if (std::filesystem::is_directory(o->out, ec))
                check_output_path(std::filesystem::path(o->out) / "flight.ulg");
              folder.imu_in_events = true;
            }
            write_flight_folder(o->out, simulator.camera(), simulator, simulator.logs(), folder);
            if (o->px4_log) write_px4_log(std::filesystem::path(o->out) / "flight.ulg", simulator.logs(), o->px4);
            if (tty) std::fprintf(stderr, "\n");
            const sim::SimulationSummary s = simulator.summary();
            std::printf(
                "simulated %s: %.1f s of flight, %lld events (%.2f MEPS mean), %lld images (%lld rendered), %.1f s "
                "wall (%.2f simulated s per wall s) into %s\n",
                o->scenario.c_str(), s.simulated_s, static_cast<long long>(s.events),
                static_cast<double>(s.events) / s.simulated_s * 1e-6, static_cast<long long>(s.steps),
                static_cast<long long>(s.renders), s.wall_s, s.simulated_s / s.wall_s, o->out.c_str());
          }};
}

}  // namespace evalt::app
