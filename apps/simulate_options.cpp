#include "simulate_options.hpp"

#include <string>

#include "commands.hpp"
#include "evalt/core/error.hpp"

namespace evalt::app {

void add_simulate_options(CLI::App& cli, SimulateOptions& o) {
  sim::FlightSimulatorConfig& c = o.sim;
  cli.add_option("--scenario", o.scenario,
                 "mission, cruise, turn, landing, rotation, quad (a racing quadrotor) or s-turn")
      ->capture_default_str();
  cli.add_option("--duration", c.duration_s, "seconds (default: the scenario's length)");
  cli.add_option("--start", c.start_s,
                 "seconds into the scenario where the flight begins (in its bank, mid-descent, low)")
      ->capture_default_str();
  cli.add_option("--seed", o.seed, "random seed")->capture_default_str();
  cli.add_option("--width", o.width, "sensor width, pixels")->capture_default_str();
  cli.add_option("--height", o.height, "sensor height, pixels")->capture_default_str();
  cli.add_option("--efps", c.efps, "readout frames per second (100..15000; 0: continuous)")->capture_default_str();
  cli.add_option("--sensitivity", o.sensitivity, "very-low, low, medium, high, very-high")->capture_default_str();
  cli.add_option("--lux", c.lux, "scene illumination (low light: ~50)")->capture_default_str();
  cli.add_option("--sensor-start", o.sensor_start,
                 "first-image (every pixel at the first image's level: switched on over it), settled (each "
                 "pixel at a random point between two of its events, as a sensor that has been recording) or "
                 "elsewhere (switched on over other ground)")
      ->capture_default_str();
  cli.add_option("--texture", o.texture, "ground texture image (tiled, mirrored)");
  cli.add_option("--texture-scale", c.texture_metres_per_pixel, "metres per texture pixel")->capture_default_str();
  cli.add_option("--buildings", c.buildings, "box buildings beside the path")->capture_default_str();
  cli.add_option("--step-px", c.max_step_px, "image motion between the images the event camera sees, px")
      ->capture_default_str();
  cli.add_option("--keyframe-px", c.keyframe_px,
                 "image motion between rendered images (--step-px .. 64 --step-px; the others interpolated)")
      ->capture_default_str();
  cli.add_option("--interpolation", o.interpolation,
                 "how the images between renders are made: hermite (per pixel, in time) or warp (reprojected "
                 "over the ground; no buildings)")
      ->capture_default_str();
  cli.add_option("--band-stride", c.band_stride,
                 "render a band of 16 rows whose own image moves slowly only every so many images, at most this many "
                 "(1..64; 1: every row of every image; not with --keyframe-px or --interpolation warp)")
      ->capture_default_str();
  cli.add_option("--distortion-k1", c.distortion[0], "the lens' radial distortion k1 (barrel: negative)")
      ->capture_default_str();
  cli.add_option("--wind-n", c.wind_ned[0], "steady wind towards north, m/s (the airspeed stays the air's)")
      ->capture_default_str();
  cli.add_option("--wind-e", c.wind_ned[1], "steady wind towards east, m/s")->capture_default_str();
  cli.add_option("--gust", c.gust_mps,
                 "horizontal gusts on top of the steady wind, m/s root-mean-square per component (Dryden spectrum)")
      ->capture_default_str();
  cli.add_option("--aoa-deg", c.angle_of_attack_deg, "the airframe's angle of attack, degrees")->capture_default_str();
  cli.add_option("--sideslip-deg", c.sideslip_deg, "the air's angle from the right of the nose, degrees")
      ->capture_default_str();
  cli.add_option("--turn-coordination", c.turn_coordination,
                 "1: coordinated turns; 0: the body keeps its pitch in the bank (a sideslip); between, a blend")
      ->capture_default_str();
  cli.add_option("--format", o.format,
                 "aedat4 or csv: a flight folder with that events file; uzh-fpv: a UZH-FPV sequence (events.txt, "
                 "imu.txt, groundtruth.txt at 200 Hz, a Kalibr camchain, calib.txt)")
      ->capture_default_str();
  cli.add_option("--threads", o.threads, "threads for the simulation (0: all cores; 1: sequential; the same events)")
      ->capture_default_str();
}

sim::FlightSimulatorConfig simulator_config(const SimulateOptions& o, const CLI::App& cli) {
  sim::FlightSimulatorConfig c = o.sim;
  if (cli.count("--duration") > 0) check_range("--duration", c.duration_s, 1e-3, 1e5);
  check_range("--start", c.start_s, 0, 3600);
  check_range("--distortion-k1", c.distortion[0], -1, 1);
  check_range("--wind-n", c.wind_ned[0], -50, 50);
  check_range("--wind-e", c.wind_ned[1], -50, 50);
  check_range("--gust", c.gust_mps, 0, 20);
  check_range("--aoa-deg", c.angle_of_attack_deg, -15, 15);
  check_range("--sideslip-deg", c.sideslip_deg, -15, 15);
  check_range("--turn-coordination", c.turn_coordination, 0, 1);
  check_range("--width", o.width, 1, 32767);
  check_range("--height", o.height, 1, 32767);
  check_range("--lux", c.lux, 1e-3, 1e6);
  check_range("--texture-scale", c.texture_metres_per_pixel, 1e-4, 1e3);
  check_range("--buildings", c.buildings, 0, 1000);
  check_range("--step-px", c.max_step_px, 0.01, 4.0);
  if (cli.count("--keyframe-px") == 0) c.keyframe_px = c.max_step_px;
  check_range("--keyframe-px", c.keyframe_px, c.max_step_px, 64 * c.max_step_px);
  check_range("--band-stride", c.band_stride, 1, 64);
  check_range("--threads", o.threads, 0, 1024);
  c.scenario = sim::parse_scenario(o.scenario);
  c.sensitivity = sim::parse_sensitivity(o.sensitivity);
  c.interpolation = sim::parse_interpolation(o.interpolation);
  c.sensor_start = sim::parse_sensor_start(o.sensor_start);
  c.resolution = {o.width, o.height};
  c.seed = o.seed;
  if (!o.texture.empty()) c.texture = o.texture;
  if (o.format != "aedat4" && o.format != "csv" && o.format != "uzh-fpv")
    throw ConfigError("--format must be aedat4, csv or uzh-fpv, got '" + o.format + "'");
  if (c.efps != 0 && (c.efps < 100 || c.efps > 15000)) throw ConfigError("--efps must be 100..15000 (or 0)");
  return c;
}

std::vector<std::filesystem::path> simulate_outputs(const std::filesystem::path& dir, const std::string& format,
                                                    bool px4_log) {
  if (format == "uzh-fpv") {
    return {dir / "events.txt", dir / "imu.txt", dir / "groundtruth.txt", dir / "camchain-imucam-evalt.yaml",
            dir / "calib.txt"};
  }
  std::vector<std::filesystem::path> outputs{dir / "events.aedat4", dir / "events.csv", dir / "imu.csv",
                                             dir / "telemetry.csv", dir / "rtk.csv",    dir / "camera.yaml"};
  if (px4_log) outputs.push_back(dir / "flight.ulg");
  return outputs;
}

}  // namespace evalt::app
