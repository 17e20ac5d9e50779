#include "evalt/sim/flight_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <new>
#include <numbers>
#include <random>

#include <Eigen/Geometry>
#include <sys/resource.h>
#include <unistd.h>

#include "evalt/core/enum_names.hpp"
#include "evalt/core/error.hpp"
#include "evalt/geometry/frames.hpp"
#include "evalt/sim/keyframe_warp.hpp"
#include "evalt/sim/scene.hpp"

namespace evalt::sim {
namespace {

constexpr double deg = std::numbers::pi / 180.0;
// Timestamps start at 1 s, as a camera clock would not start at zero.
constexpr std::int64_t clock_start_us = 1'000'000;
constexpr double gib = 1024.0 * 1024.0 * 1024.0;

std::vector<Building> make_buildings(int n, const Trajectory& trajectory, std::uint64_t seed) {
  std::vector<Building> out;
  std::mt19937_64 rng(seed ^ 0xB1D5ull);
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < n; ++k) {
    // Beside the path, 30-80 m to one side of a point on it.
    const FlightState s = trajectory.state(u(rng) * trajectory.duration());
    const Eigen::Vector3d fwd = s.velocity.norm() > 1 ? s.velocity.normalized() : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d side(-fwd.y(), fwd.x(), 0);
    // One draw per statement: the order of draws inside one expression is the compiler's.
    const double sign = u(rng) < 0.5 ? -1 : 1, distance = 30 + 50 * u(rng);
    const Eigen::Vector3d c = s.position + side * (sign * distance);
    const double w = 8 + 15 * u(rng), l = 8 + 20 * u(rng);
    out.push_back({c.x() - l / 2, c.x() + l / 2, c.y() - w / 2, c.y() + w / 2, 6 + 14 * u(rng),
                   static_cast<float>(0.5 + 0.8 * u(rng))});
  }
  return out;
}

EventCameraConfig event_camera_config(const FlightSimulatorConfig& config) {
  EventCameraConfig ec;
  ec.contrast_on = ec.contrast_off = contrast_threshold(config.sensitivity);
  ec.noise_rate_hz = 0.05 * 0.27 / ec.contrast_on;  // more sensitive, more background activity
  ec.efps = config.efps;
  ec.lux = config.lux;
  ec.seed = config.seed;
  ec.settled_start = config.sensor_start == SensorStart::settled;
  return ec;
}

constexpr EnumName<SensorStart> sensor_start_names[] = {
    {SensorStart::first_image, "first-image"},
    {SensorStart::settled, "settled"},
    {SensorStart::elsewhere, "elsewhere"},
};

constexpr EnumName<Interpolation> interpolation_names[] = {
    {Interpolation::hermite, "hermite"},
    {Interpolation::warp, "warp"},
};

/// The resolution and the estimate, for the messages.
std::string memory_figure(const FlightSimulatorConfig& config) {
  char out[96];
  std::snprintf(out, sizeof out, "%dx%d needs about %.1f GiB", config.resolution.width, config.resolution.height,
                static_cast<double>(simulator_memory_bytes(config)) / gib);
  return out;
}

[[noreturn]] void out_of_memory(const FlightSimulatorConfig& config) {
  const std::uint64_t usable = usable_memory_bytes();
  char has[64] = "";
  if (usable > 0) std::snprintf(has, sizeof has, ", this machine has %.1f GiB", static_cast<double>(usable) / gib);
  throw ConfigError("simulate: out of memory: " + memory_figure(config) + has);
}

}  // namespace

std::uint64_t simulator_memory_bytes(const FlightSimulatorConfig& config) {
  // Per pixel: the event camera's reference, level, previous level and two thresholds (floats)
  // and its firing times (3 x int64); the renderer's ray (3 floats); the two renders, their
  // time derivatives with keyframes, and the image between (floats); a step's events, one per
  // pixel, in the buffer handed out and in the camera's ordered copy.
  const bool rates = config.keyframe_px > config.max_step_px && config.interpolation == Interpolation::hermite;
  const std::uint64_t per_pixel = 5 * sizeof(float) + 3 * sizeof(std::int64_t) + 3 * sizeof(float) +
                                  (rates ? 4 : 2) * sizeof(float) + sizeof(float) + 2 * sizeof(Event);
  const auto w = static_cast<std::uint64_t>(std::max(config.resolution.width, 0));
  const auto h = static_cast<std::uint64_t>(std::max(config.resolution.height, 0));
  return w * h * per_pixel;
}

std::uint64_t usable_memory_bytes() {
  std::uint64_t usable = 0;
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  if (pages > 0 && page > 0) usable = static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page);
  rlimit limit{};
  if (::getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY &&
      (usable == 0 || limit.rlim_cur < usable)) {
    usable = static_cast<std::uint64_t>(limit.rlim_cur);
  }
  return usable;
}

void check_simulator_memory(const FlightSimulatorConfig& config, std::uint64_t available) {
  if (available == 0 || simulator_memory_bytes(config) <= available) return;
  char has[64];
  std::snprintf(has, sizeof has, ", this machine has %.1f GiB", static_cast<double>(available) / gib);
  throw ConfigError("simulate: " + memory_figure(config) + has);
}

Interpolation parse_interpolation(std::string_view name) {
  return parse_enum(interpolation_names, name, "interpolation");
}

std::string_view to_string(Interpolation i) noexcept { return enum_name(interpolation_names, i); }

SensorStart parse_sensor_start(std::string_view name) { return parse_enum(sensor_start_names, name, "sensor start"); }

std::string_view to_string(SensorStart s) noexcept { return enum_name(sensor_start_names, s); }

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
  // The simulated camera is the one the events were made with.
  cam.focal_length_sigma = 0;
  cam.tilt_sigma_deg = 0;
  cam.validate();  // which refuses a distortion that leaves pixels without a ray
  return cam;
}

FlightSimulator::FlightSimulator(Config config) : config_(std::move(config)) {
  if (config_.keyframe_px == 0) config_.keyframe_px = config_.max_step_px;
  if (!(config_.max_step_px > 0) || !(config_.keyframe_px >= config_.max_step_px) ||
      !(config_.keyframe_px <= 64 * config_.max_step_px) || config_.min_step_us < 1 ||
      config_.max_step_us < config_.min_step_us) {
    throw ConfigError("simulate: bad step limits");
  }
  if (config_.band_stride < 1 || config_.band_stride > 64) throw ConfigError("simulate: the band stride must be 1..64");
  if (!(config_.settle_px >= 0 && config_.settle_px <= 4096)) throw ConfigError("simulate: settle_px must be 0..4096");
  if (config_.band_stride > 1 &&
      (config_.keyframe_px != config_.max_step_px || config_.interpolation != Interpolation::hermite)) {
    throw ConfigError("simulate: a band stride renders every band's own images: not with keyframes or the warp");
  }
  if (config_.interpolation == Interpolation::warp && config_.buildings > 0) {
    throw ConfigError("simulate: the warp interpolation reprojects over flat ground: not with buildings");
  }
  check_simulator_memory(config_, usable_memory_bytes());
  try {
    build();
  } catch (const std::bad_alloc&) {
    out_of_memory(config_);
  }
}

void FlightSimulator::build() {
  trajectory_ = std::make_unique<Trajectory>(Trajectory::Config{.scenario = config_.scenario,
                                                                .duration_s = config_.duration_s,
                                                                .start_s = config_.start_s,
                                                                .wind_ned = config_.wind_ned,
                                                                .angle_of_attack_deg = config_.angle_of_attack_deg,
                                                                .sideslip_deg = config_.sideslip_deg,
                                                                .turn_coordination = config_.turn_coordination,
                                                                .gust_mps = config_.gust_mps,
                                                                .gust_seed = config_.seed});
  camera_ = simulated_camera(config_);
  texture_ = std::make_unique<GroundTexture>(
      GroundTexture::Config{config_.seed, config_.texture, config_.texture_metres_per_pixel});
  renderer_ = std::make_unique<SceneRenderer>(camera_, *texture_,
                                              make_buildings(config_.buildings, *trajectory_, config_.seed));
  if (config_.interpolation == Interpolation::warp) warp_ = std::make_unique<KeyframeWarp>(camera_, *renderer_);
  sensor_ = std::make_unique<EventCamera>(config_.resolution, event_camera_config(config_));
  make_logs();

  end_us_ = static_cast<std::int64_t>(std::llround(trajectory_->duration() * 1e6));
  render(0, key_b_);
  if (config_.sensor_start != SensorStart::first_image) {
    settle();
  } else {
    sensor_->reset(key_b_.log_image, clock_start_us);
  }
  seen_ = &key_b_.log_image;
}

void FlightSimulator::settle() {
  // Drawn between two events, the pixels' references are free of the first image, but not of
  // the ground's fine texture: pixels that its small flicker takes to a threshold would have
  // fired long ago, and without this they fire at once (over a meadow, four times the steady
  // event rate in the first 20 ms, back to it after 0.3 s). So the sensor first watches the
  // ground the flight's first state would have passed over at constant velocity.
  const FlightState first = trajectory_->state(0);
  const Eigen::Matrix3d R = camera_attitude(first);
  const auto dt_us = std::clamp(static_cast<std::int64_t>(step_us(0)), config_.min_step_us, config_.max_step_us);
  auto steps = static_cast<std::int64_t>(std::ceil(config_.settle_px / config_.max_step_px - 1e-9));
  if (config_.sensor_start == SensorStart::elsewhere) steps = std::max<std::int64_t>(steps, 1);
  if (steps == 0) {
    sensor_->reset(key_b_.log_image, clock_start_us);
    return;
  }
  const bool elsewhere = config_.sensor_start == SensorStart::elsewhere;
  const cv::Range rows(0, camera_.resolution.height);
  cv::Mat image(camera_.resolution, CV_32F);
  EventBuffer dropped;
  const auto watch = [&](const cv::Mat& view, std::int64_t t) {
    sensor_->step(view, t, dropped);
    dropped.clear();
  };
  for (std::int64_t k = steps; k > 0; --k) {
    const Eigen::Vector3d p = first.position - first.velocity * (static_cast<double>(k * dt_us) * 1e-6);
    const std::int64_t t = clock_start_us - k * dt_us;
    if (k == steps && elsewhere) {
      renderer_->render_rows(R, p + Eigen::Vector3d(800, 600, 0), image, rows);
      sensor_->reset(image, t - dt_us);
    }
    renderer_->render_rows(R, p, image, rows);
    if (k == steps && !elsewhere) {
      sensor_->reset(image, t);
    } else {
      watch(image, t);
    }
  }
  watch(key_b_.log_image, clock_start_us);
}

Eigen::Matrix3d FlightSimulator::camera_attitude(const FlightState& s) const {
  return s.R_world_body * R_body_cam(config_.tilt_deg * deg);
}

void FlightSimulator::place(std::int64_t t_us, Keyframe& key) {
  const FlightState s = trajectory_->state(static_cast<double>(t_us) * 1e-6);
  key.t_us = t_us;
  key.R_world_cam = camera_attitude(s);
  key.position = s.position;
  // The camera is rigid on the body: its angular velocity in the world is the body's.
  key.velocity = s.velocity;
  key.angular_velocity = s.R_world_body * s.rate_body;
  key.log_image.create(camera_.resolution, CV_32F);
  if (renders_rates()) key.log_rate.create(camera_.resolution, CV_32F);
  ++summary_.renders;
}

void FlightSimulator::render_rows(Keyframe& key, cv::Range rows) const {
  if (renders_rates()) {
    const CameraMotion motion{key.velocity, key.angular_velocity};
    renderer_->render_rows(key.R_world_cam, key.position, motion, key.log_image, key.log_rate, rows);
  } else {
    renderer_->render_rows(key.R_world_cam, key.position, key.log_image, rows);  // no rate needed
  }
}

void FlightSimulator::render(std::int64_t t_us, Keyframe& key) {
  place(t_us, key);
  render_rows(key, cv::Range(0, camera_.resolution.height));
}

void FlightSimulator::warp(double s) {
  const FlightState state = trajectory_->state(static_cast<double>(t_us_) * 1e-6);
  const Eigen::Matrix3d R = camera_attitude(state);
  // The image times may lie a little outside the renders' (after a change of step length).
  warp_->warp({key_a_.log_image, key_a_.R_world_cam, key_a_.position},
              {key_b_.log_image, key_b_.R_world_cam, key_b_.position}, std::clamp(s, 0.0, 1.0), R, state.position,
              log_image_);
}

void FlightSimulator::interpolate_rows(double s, cv::Range rows) {
  // Cubic Hermite basis on [0, 1]; the derivatives scale by the interval, in seconds.
  const double dt = static_cast<double>(key_b_.t_us - key_a_.t_us) * 1e-6;
  const auto h00 = static_cast<float>((1 + 2 * s) * (1 - s) * (1 - s)), h01 = 1 - h00;
  const auto h10 = static_cast<float>(s * (1 - s) * (1 - s) * dt), h11 = static_cast<float>(s * s * (s - 1) * dt);
  const auto linear = static_cast<float>(s);
  for (int y = rows.start; y < rows.end; ++y) {
    const auto *l0 = key_a_.log_image.ptr<float>(y), *l1 = key_b_.log_image.ptr<float>(y);
    const auto *d0 = key_a_.log_rate.ptr<float>(y), *d1 = key_b_.log_rate.ptr<float>(y);
    float* out = log_image_.ptr<float>(y);
    for (int x = 0; x < log_image_.cols; ++x) {
      const float cubic = h00 * l0[x] + h01 * l1[x] + h10 * d0[x] + h11 * d1[x];
      // A derivative not modelled (NaN, a building) leaves that pixel linear.
      out[x] = cubic == cubic ? cubic : l0[x] + linear * (l1[x] - l0[x]);
    }
  }
}

FlightSimulator::~FlightSimulator() = default;

double FlightSimulator::probe_motion_px(const Pose& a, const Pose& b, double u, double v) const {
  const auto& [Ra, pa] = a;
  const auto& [Rb, pb] = b;
  const cv::Point2d pixel(u * (camera_.resolution.width - 1), v * (camera_.resolution.height - 1));
  const double depth = renderer_->depth_at(Ra, pa, u, v);
  // Far points (sky) move by rotation alone: put them at 1 km.
  const Eigen::Vector3d X = pa + Ra * camera_.direction(pixel) * (std::isfinite(depth) ? depth : 1000.0);
  const Eigen::Vector3d q = Rb.transpose() * (X - pb);
  if (q.z() <= 1e-3) return std::numeric_limits<double>::infinity();
  const cv::Point2d moved = camera_.project(q);
  return std::hypot(moved.x - pixel.x, moved.y - pixel.y);
}

FlightSimulator::Pose FlightSimulator::pose_at(std::int64_t t_us) const {
  const FlightState s = trajectory_->state(static_cast<double>(t_us) * 1e-6);
  return {camera_attitude(s), s.position};
}

double FlightSimulator::step_us(std::int64_t t_us) const {
  // Step so that no sampled pixel moves more than max_step_px: probe the image motion of a
  // grid of scene points over 1 ms, then scale.
  const double probe = 1e-3;
  const Pose p0 = pose_at(t_us);
  const FlightState s1 = trajectory_->state(static_cast<double>(t_us) * 1e-6 + probe);
  const Pose p1{camera_attitude(s1), s1.position};
  double max_px = 0;
  for (int gy = 0; gy <= 6; ++gy) {
    for (int gx = 0; gx <= 8; ++gx) {
      const double moved_px = probe_motion_px(p0, p1, gx / 8.0, gy / 6.0);
      if (std::isfinite(moved_px)) max_px = std::max(max_px, moved_px);  // not behind the camera
    }
  }
  const double px_per_s = max_px / probe;
  return px_per_s > 0 ? config_.max_step_px / px_per_s * 1e6 : static_cast<double>(config_.max_step_us);
}

double FlightSimulator::band_motion_px(int y0, int y1, std::size_t a, std::size_t b) const {
  // step_us' probe, over the band's top and bottom rows and from one image time to the other;
  // a probe behind the camera makes the motion unbounded.
  const int height = camera_.resolution.height;
  double max_px = 0;
  for (const int y : {y0, y1 - 1}) {
    const double v = height > 1 ? y / static_cast<double>(height - 1) : 0.0;
    for (int gx = 0; gx <= 8; ++gx)
      max_px = std::max(max_px, probe_motion_px(epoch_poses_[a], epoch_poses_[b], gx / 8.0, v));
  }
  return max_px;
}

void FlightSimulator::start_band_epoch() {
  // The next band_stride image times, as the step rule gives them one after the other.
  epoch_us_.assign(1, t_us_);
  while (static_cast<int>(epoch_us_.size()) <= config_.band_stride && epoch_us_.back() < end_us_) {
    const auto dt =
        std::clamp(static_cast<std::int64_t>(step_us(epoch_us_.back())), config_.min_step_us, config_.max_step_us);
    epoch_us_.push_back(std::min(end_us_, epoch_us_.back() + dt));
  }
  epoch_poses_.clear();
  for (const std::int64_t t : epoch_us_) epoch_poses_.push_back(pose_at(t));
  // Each band's renders: from each, the farthest image of the epoch its own motion reaches
  // within max_step_px (at least the next); the epoch's last image is rendered for every band.
  const int images = static_cast<int>(epoch_us_.size()) - 1;
  const int height = camera_.resolution.height;
  band_renders_.resize(static_cast<std::size_t>((height + band_rows - 1) / band_rows));
  band_segment_.assign(band_renders_.size(), 0);
  for (std::size_t band = 0; band < band_renders_.size(); ++band) {
    const int y0 = static_cast<int>(band) * band_rows, y1 = std::min(height, y0 + band_rows);
    std::vector<int>& renders = band_renders_[band];
    renders.assign(1, 0);
    while (renders.back() < images) {
      const int from = renders.back();
      int to = from + 1;
      while (to < images && band_motion_px(y0, y1, static_cast<std::size_t>(from), static_cast<std::size_t>(to + 1)) <=
                                config_.max_step_px) {
        ++to;
      }
      renders.push_back(to);
    }
  }
  substeps_ = images;
  substep_ = 0;
  if (key_a_.log_image.empty()) key_a_.log_image.create(key_b_.log_image.size(), CV_32F);
  log_image_.create(key_b_.log_image.size(), CV_32F);
}

void FlightSimulator::show(const cv::Mat& log_image, EventBuffer& batch, const EventCamera::RowFill& fill) {
  sensor_->step(log_image, t_us_ + clock_start_us, batch, fill);
  seen_ = &log_image;
}

void FlightSimulator::make_band_rows(int j, std::size_t band, cv::Range rows) {
  const std::vector<int>& renders = band_renders_[band];
  const std::size_t segment = band_segment_[band];  // renders[segment] < j <= renders[segment + 1]
  const int left = renders[segment], right = renders[segment + 1];
  if (j - 1 == left) {
    // A new stretch between this band's renders: the last becomes its start, and its end is
    // rendered now, ahead.
    if (right - left > 1) key_b_.log_image.rowRange(rows).copyTo(key_a_.log_image.rowRange(rows));
    const auto& [R, p] = epoch_poses_[static_cast<std::size_t>(right)];
    renderer_->render_rows(R, p, key_b_.log_image, rows);
  }
  if (j == right) {
    key_b_.log_image.rowRange(rows).copyTo(log_image_.rowRange(rows));
    return;
  }
  // Linear in time between the two renders: the event camera's own model of a step, so the
  // band's events are those of one step from render to render.
  const std::int64_t t0 = epoch_us_[static_cast<std::size_t>(left)], t1 = epoch_us_[static_cast<std::size_t>(right)];
  const auto w = static_cast<float>(static_cast<double>(t_us_ - t0) / static_cast<double>(t1 - t0));
  for (int y = rows.start; y < rows.end; ++y) {
    const float* a = key_a_.log_image.ptr<float>(y);
    const float* b = key_b_.log_image.ptr<float>(y);
    float* out = log_image_.ptr<float>(y);
    for (int x = 0; x < log_image_.cols; ++x) out[x] = a[x] + w * (b[x] - a[x]);
  }
}

void FlightSimulator::step_bands(EventBuffer& batch) {
  if (substep_ == substeps_) start_band_epoch();
  const int j = ++substep_;
  t_us_ = epoch_us_[static_cast<std::size_t>(j)];
  // Each chunk of the event camera's makes its bands' rows; the bands move on to their next
  // stretch after the image is seen.
  show(log_image_, batch, [&](cv::Range rows) {
    for (int y = rows.start; y < rows.end; y = (y / band_rows + 1) * band_rows) {
      const int band = y / band_rows;
      make_band_rows(j, static_cast<std::size_t>(band), cv::Range(y, std::min(rows.end, (band + 1) * band_rows)));
    }
  });
  const int height = camera_.resolution.height;
  for (std::size_t band = 0; band < band_renders_.size(); ++band) {
    const std::vector<int>& renders = band_renders_[band];
    std::size_t& segment = band_segment_[band];
    const int y0 = static_cast<int>(band) * band_rows;
    if (j - 1 == renders[segment]) rendered_rows_ += std::min(height, y0 + band_rows) - y0;
    if (j == renders[segment + 1]) ++segment;
  }
}

bool FlightSimulator::read(EventBuffer& batch) {
  batch.clear();
  if (t_us_ >= end_us_) return false;
  try {
    if (config_.band_stride > 1) {
      step_bands(batch);
    } else {
      step_keyframes(batch);
    }
  } catch (const std::bad_alloc&) {
    out_of_memory(config_);  // under a limit the estimate did not see: the figure, not "bad_alloc"
  }
  summary_.events += static_cast<std::int64_t>(batch.size());
  ++summary_.steps;
  return true;
}

void FlightSimulator::step_keyframes(EventBuffer& batch) {
  bool rendering = false;  // key_b_, in this step's pass
  if (substep_ == substeps_) {
    // The next render: as many image steps on as keyframe_px allows, each at most max_step_px
    // of image motion (as measured now) and max_step_us long.
    std::swap(key_a_, key_b_);
    substeps_ = std::max(1, static_cast<int>(std::floor(config_.keyframe_px / config_.max_step_px + 1e-9)));
    const auto dt = std::clamp(static_cast<std::int64_t>(step_us(t_us_)), config_.min_step_us, config_.max_step_us);
    const std::int64_t t_b = std::min(end_us_, t_us_ + substeps_ * dt);
    substeps_ = static_cast<int>(std::clamp<std::int64_t>(t_b - t_us_, 1, substeps_));
    images_begin_us_ = t_us_;
    images_end_us_ = t_b;
    // Reprojected images are a little blurred and a render is not: a step that showed the
    // render made about 1.5 times the events of those between. So the renders lie half an
    // image step after the images, and the event camera sees only reprojections.
    // The warp reads the renders across rows, so it renders whole before; the others render by
    // the event camera's chunks, as they see them.
    if (warp_) {
      render(std::min(end_us_, t_b + (t_b - t_us_) / (2 * substeps_)), key_b_);
    } else {
      place(t_b, key_b_);
      rendering = true;
    }
    substep_ = 0;
  }
  ++substep_;
  t_us_ = images_begin_us_ + (images_end_us_ - images_begin_us_) * substep_ / substeps_;
  const std::int64_t span = key_b_.t_us - key_a_.t_us;
  const double s = span > 0 ? static_cast<double>(t_us_ - key_a_.t_us) / static_cast<double>(span) : 1.0;
  if (warp_) {
    warp(s);
    show(log_image_, batch, [](cv::Range) {});
    return;
  }
  const bool between = substep_ < substeps_;
  if (between) log_image_.create(camera_.resolution, CV_32F);
  show(between ? log_image_ : key_b_.log_image, batch, [&](cv::Range rows) {
    if (rendering) render_rows(key_b_, rows);
    if (between) interpolate_rows(s, rows);
  });
}

std::vector<PoseSample> FlightSimulator::poses_zup(double rate_hz) const {
  if (!(rate_hz > 0 && rate_hz <= 10'000)) throw ConfigError("simulate: the pose rate must be in (0, 10000] Hz");
  std::vector<PoseSample> out;
  for (std::int64_t k = 0;; ++k) {
    const auto t_us = static_cast<std::int64_t>(std::llround(static_cast<double>(k) * 1e6 / rate_hz));
    if (t_us > end_us_) break;
    out.push_back(zup_pose(trajectory_->state(static_cast<double>(t_us) * 1e-6), clock_start_us + t_us));
  }
  return out;
}

double FlightSimulator::progress() const noexcept {
  return end_us_ > 0 ? static_cast<double>(t_us_) / static_cast<double>(end_us_) : 1.0;
}

SimulationSummary FlightSimulator::summary() const {
  SimulationSummary s = summary_;
  if (config_.band_stride > 1 && s.steps > 0) {
    const std::int64_t height = camera_.resolution.height;
    s.renders += rendered_rows_ / height;
    s.band_rendered_fraction = static_cast<double>(rendered_rows_) / static_cast<double>(s.steps * height);
  }
  s.simulated_s = static_cast<double>(t_us_) * 1e-6;
  s.wall_s = wall_.ms() * 1e-3;
  if (warp_ && warp_->pixels() > 0) {
    s.warp_rendered_fraction = static_cast<double>(warp_->rendered_pixels()) / static_cast<double>(warp_->pixels());
  }
  return s;
}

void FlightSimulator::make_logs() {
  const Trajectory& trajectory = *trajectory_;
  std::mt19937_64 rng(config_.seed ^ 0x5E45ull);
  std::normal_distribution<double> n01(0, 1);
  // Drawn z, y, x, one per statement (the order of a constructor's arguments is the compiler's).
  Eigen::Vector3d bias;
  for (int k = 2; k >= 0; --k) bias[k] = config_.gyro_bias_sigma * n01(rng);
  const double imu_dt = 1.0 / config_.imu_rate_hz;
  for (double ti = 0; ti <= trajectory.duration() + 1e-9; ti += imu_dt) {
    const FlightState s = trajectory.state(ti);
    // Specific force: acceleration minus gravity, in the body frame (NED gravity is +z).
    const double h = 1e-3;
    const FlightState a = trajectory.state(std::max(0.0, ti - h)),
                      b = trajectory.state(std::min(trajectory.duration(), ti + h));
    const Eigen::Vector3d accel_world = (b.velocity - a.velocity) / std::max(b.t - a.t, 1e-9);
    const Eigen::Vector3d f = s.R_world_body.transpose() * (accel_world - Eigen::Vector3d(0, 0, 9.81));
    const Eigen::Vector3d w = s.rate_body + bias;
    logs_.imu.push_back({clock_start_us + static_cast<std::int64_t>(std::llround(ti * 1e6)),
                         w.x() + config_.gyro_noise * n01(rng), w.y() + config_.gyro_noise * n01(rng),
                         w.z() + config_.gyro_noise * n01(rng), f.x() + config_.accel_noise * n01(rng),
                         f.y() + config_.accel_noise * n01(rng), f.z() + config_.accel_noise * n01(rng)});
  }
  // The GPS velocity's noise has its own generator: the other logs stay as they were.
  std::mt19937_64 gps_rng(config_.seed ^ 0x6E55ull);
  const double telemetry_dt = 1.0 / config_.telemetry_rate_hz;
  const double keep =
      config_.gps_velocity_correlation_s > 0 ? std::exp(-telemetry_dt / config_.gps_velocity_correlation_s) : 0;
  const double v = config_.gps_velocity_noise;
  // Drawn one axis after another (the order of a constructor's arguments is the compiler's).
  const auto draw = [&](double sigma) {
    Eigen::Vector3d e;
    for (int k = 0; k < 3; ++k) e[k] = sigma * n01(gps_rng);
    return e;
  };
  Eigen::Vector3d gps_error = draw(v);  // stationary from the start
  for (double ti = 0; ti <= trajectory.duration() + 1e-9; ti += telemetry_dt) {
    const FlightState s = trajectory.state(ti);
    const double a = config_.attitude_noise_deg * deg;
    const Eigen::Vector3d gps = s.velocity + gps_error;
    TelemetrySample t{clock_start_us + static_cast<std::int64_t>(std::llround(ti * 1e6)),
                      std::max(0.0, s.airspeed + config_.airspeed_noise * n01(rng)),
                      s.roll + a * n01(rng),
                      s.pitch + a * n01(rng),
                      s.yaw + a * n01(rng),
                      gps.head<2>().norm()};
    t.vn = gps.x();
    t.ve = gps.y();
    t.vd = gps.z();
    gps_error = keep * gps_error + draw(v * std::sqrt(1 - keep * keep));
    logs_.telemetry.push_back(t);
  }
  for (double ti = 0; ti <= trajectory.duration() + 1e-9; ti += 1.0 / config_.truth_rate_hz) {
    const FlightState s = trajectory.state(ti);
    logs_.truth.push_back({clock_start_us + static_cast<std::int64_t>(std::llround(ti * 1e6)),
                           s.altitude + config_.truth_noise * n01(rng), std::string(s.phase)});
  }
}

}  // namespace evalt::sim
