#include "evalt/sim/flight_simulator.hpp"

#include <chrono>
#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "evalt/core/error.hpp"
#include "evalt/geometry/frames.hpp"
#include "evalt/io/aedat4.hpp"
#include "evalt/io/csv_event_writer.hpp"
#include "evalt/io/sample_csv.hpp"
#include "evalt/sim/scene.hpp"

namespace evalt::sim {
namespace {

constexpr double deg = 3.14159265358979323846 / 180.0;

/// Events go to AEDAT4 or CSV through one interface.
struct EventSink {
  std::optional<Aedat4Writer> aedat;
  std::optional<CsvEventWriter> csv;
  void write(EventView e) {
    if (aedat) aedat->write_events(e); else csv->write(e);
  }
};

std::vector<Building> make_buildings(int n, const Trajectory& trajectory, std::uint64_t seed) {
  std::vector<Building> out;
  std::mt19937_64 rng(seed ^ 0xB1D5ull);
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < n; ++k) {
    // Beside the path, 30-80 m to one side of a point on it.
    const FlightState s = trajectory.state(u(rng) * trajectory.duration());
    const Eigen::Vector3d fwd = s.velocity.norm() > 1 ? s.velocity.normalized() : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d side(-fwd.y(), fwd.x(), 0);
    const Eigen::Vector3d c = s.position + side * ((u(rng) < 0.5 ? -1 : 1) * (30 + 50 * u(rng)));
    const double w = 8 + 15 * u(rng), l = 8 + 20 * u(rng);
    out.push_back({c.x() - l / 2, c.x() + l / 2, c.y() - w / 2, c.y() + w / 2, 6 + 14 * u(rng),
                   static_cast<float>(0.5 + 0.8 * u(rng))});
  }
  return out;
}

}  // namespace

CameraModel simulated_camera(const FlightSimulatorConfig& config) {
  CameraModel cam;
  cam.resolution = config.resolution;
  cam.fx = cam.fy = 0.5 * config.resolution.width / std::tan(0.5 * config.horizontal_fov_deg * deg);
  cam.cx = 0.5 * (config.resolution.width - 1);
  cam.cy = 0.5 * (config.resolution.height - 1);
  cam.distortion = config.distortion;
  cam.tilt_deg = config.tilt_deg;
  // The IMU is the flight controller's, in the body frame: w_cam = R_cam_body w_body.
  cam.R_cam_imu = R_body_cam(config.tilt_deg * deg).transpose();
  cam.validate();
  return cam;
}

SimulationSummary simulate_flight(const FlightSimulatorConfig& config, const std::filesystem::path& folder,
                                  const std::function<void(double)>& progress) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (!(config.max_step_px > 0) || config.min_step_us < 1 || config.max_step_us < config.min_step_us) {
    throw ConfigError("simulate: bad step limits");
  }
  const Trajectory trajectory({config.scenario, config.duration_s, config.wind_ned, 3.0});
  const CameraModel camera = simulated_camera(config);
  const GroundTexture texture({config.seed, config.texture, config.texture_metres_per_pixel});
  const SceneRenderer renderer(camera, texture, make_buildings(config.buildings, trajectory, config.seed));
  EventCameraConfig ec;
  ec.contrast_on = ec.contrast_off = contrast_threshold(config.sensitivity);
  ec.noise_rate_hz = 0.05 * 0.27 / ec.contrast_on;  // more sensitive, more background activity
  ec.efps = config.efps;
  ec.lux = config.lux;
  ec.seed = config.seed;
  EventCamera sensor(config.resolution, ec);

  std::error_code ec_dir;
  std::filesystem::create_directories(folder, ec_dir);
  if (ec_dir) throw InputError(folder.string(), "cannot create the output folder: " + ec_dir.message());

  EventSink sink;
  if (config.aedat4) {
    sink.aedat.emplace(folder / "events.aedat4", Aedat4WriterConfig{.compression = Aedat4Compression::lz4,
                                                                    .resolution = config.resolution,
                                                                    .source = "evalt-simulator",
                                                                    .with_imu_stream = false});
  } else {
    sink.csv.emplace(folder / "events.csv");
  }

  const Eigen::Matrix3d R_body_cam_ = R_body_cam(config.tilt_deg * deg);
  const auto pose = [&](double t, Eigen::Matrix3d& R, Eigen::Vector3d& p) {
    const FlightState s = trajectory.state(t);
    R = s.R_world_body * R_body_cam_;
    p = s.position;
  };

  SimulationSummary summary;
  summary.camera = camera;
  const auto end_us = static_cast<std::int64_t>(std::llround(trajectory.duration() * 1e6));
  // Timestamps start at 1 s, as a camera clock would not start at zero.
  const std::int64_t t_offset = 1'000'000;
  cv::Mat log_image;
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  pose(0, R, p);
  renderer.render(R, p, log_image);
  sensor.reset(log_image, t_offset);
  EventBuffer events;
  std::int64_t t = 0;
  while (t < end_us) {
    // Step so that no sampled pixel moves more than max_step_px: probe the image motion of a
    // grid of scene points over 1 ms, then scale.
    const double probe = 1e-3;
    Eigen::Matrix3d R1;
    Eigen::Vector3d p1;
    pose(static_cast<double>(t) * 1e-6 + probe, R1, p1);
    double max_px = 0;
    for (int gy = 0; gy <= 6; ++gy) {
      for (int gx = 0; gx <= 8; ++gx) {
        const double u = gx / 8.0, v = gy / 6.0;
        const cv::Point2d pixel(u * (camera.resolution.width - 1), v * (camera.resolution.height - 1));
        const double depth = renderer.depth_at(R, p, u, v);
        const Eigen::Vector3d d_cam = camera.direction(pixel);
        // Far points (sky) move by rotation alone: put them at 1 km.
        const Eigen::Vector3d X = p + R * d_cam * (std::isfinite(depth) ? depth : 1000.0);
        const Eigen::Vector3d q = R1.transpose() * (X - p1);
        if (q.z() <= 1e-3) continue;
        const cv::Point2d moved = camera.project(q);
        max_px = std::max(max_px, std::hypot(moved.x - pixel.x, moved.y - pixel.y));
      }
    }
    const double px_per_s = max_px / probe;
    auto dt = static_cast<std::int64_t>(px_per_s > 0 ? config.max_step_px / px_per_s * 1e6 : config.max_step_us);
    dt = std::clamp(dt, config.min_step_us, config.max_step_us);
    t = std::min(end_us, t + dt);
    pose(static_cast<double>(t) * 1e-6, R, p);
    renderer.render(R, p, log_image);
    events.clear();
    sensor.step(log_image, t + t_offset, events);
    sink.write(events);
    summary.events += static_cast<std::int64_t>(events.size());
    ++summary.steps;
    if (progress) progress(static_cast<double>(t) / static_cast<double>(end_us));
  }

  // The other sensors, sampled from the same trajectory.
  std::mt19937_64 rng(config.seed ^ 0x5E45ull);
  std::normal_distribution<double> n01(0, 1);
  const Eigen::Vector3d bias(config.gyro_bias_sigma * n01(rng), config.gyro_bias_sigma * n01(rng),
                             config.gyro_bias_sigma * n01(rng));
  std::vector<ImuSample> imu;
  const double imu_dt = 1.0 / config.imu_rate_hz;
  for (double ti = 0; ti <= trajectory.duration() + 1e-9; ti += imu_dt) {
    const FlightState s = trajectory.state(ti);
    // Specific force: acceleration minus gravity, in the body frame (NED gravity is +z).
    const double h = 1e-3;
    const FlightState a = trajectory.state(std::max(0.0, ti - h)), b = trajectory.state(std::min(trajectory.duration(), ti + h));
    const Eigen::Vector3d accel_world = (b.velocity - a.velocity) / std::max(b.t - a.t, 1e-9);
    const Eigen::Vector3d f = s.R_world_body.transpose() * (accel_world - Eigen::Vector3d(0, 0, 9.81));
    const Eigen::Vector3d w = s.rate_body + bias;
    imu.push_back({t_offset + static_cast<std::int64_t>(std::llround(ti * 1e6)), w.x() + config.gyro_noise * n01(rng),
                   w.y() + config.gyro_noise * n01(rng), w.z() + config.gyro_noise * n01(rng),
                   f.x() + config.accel_noise * n01(rng), f.y() + config.accel_noise * n01(rng),
                   f.z() + config.accel_noise * n01(rng)});
  }
  std::vector<TelemetrySample> telemetry;
  for (double ti = 0; ti <= trajectory.duration() + 1e-9; ti += 1.0 / config.telemetry_rate_hz) {
    const FlightState s = trajectory.state(ti);
    const double a = config.attitude_noise_deg * deg;
    Eigen::Vector3d ground = s.velocity;
    ground.z() = 0;
    telemetry.push_back({t_offset + static_cast<std::int64_t>(std::llround(ti * 1e6)),
                         std::max(0.0, s.airspeed + config.airspeed_noise * n01(rng)), s.roll + a * n01(rng),
                         s.pitch + a * n01(rng), s.yaw + a * n01(rng), ground.norm()});
  }
  std::vector<GroundTruthSample> truth;
  for (double ti = 0; ti <= trajectory.duration() + 1e-9; ti += 1.0 / config.truth_rate_hz) {
    const FlightState s = trajectory.state(ti);
    truth.push_back({t_offset + static_cast<std::int64_t>(std::llround(ti * 1e6)),
                     s.altitude + config.truth_noise * n01(rng), std::string(s.phase)});
  }
  write_imu_csv(folder / "imu.csv", imu);
  write_telemetry_csv(folder / "telemetry.csv", telemetry);
  write_ground_truth_csv(folder / "rtk.csv", truth);
  write_camera_yaml(folder / "camera.yaml", camera);
  if (sink.aedat) sink.aedat->close(); else sink.csv->close();

  summary.simulated_s = trajectory.duration();
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return summary;
}

}  // namespace evalt::sim
