#pragma once
/// @file
/// A synthetic event-camera flight with its sensor logs and ground truth, made in memory: the
/// events as a stream pulled step by step, the logs whole. `evalt simulate` writes one as a
/// flight folder (`evalt/io/flights/flight_folder.hpp`); tests and `evalt bench` use it directly.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/types.hpp>

#include "evalt/core/event_source.hpp"
#include "evalt/core/samples.hpp"
#include "evalt/core/stopwatch.hpp"
#include "evalt/geometry/camera_model.hpp"
#include "evalt/sim/event_camera.hpp"
#include "evalt/sim/trajectory.hpp"

namespace evalt::sim {

/// How the images between two renders are made.
enum class Interpolation {
  /// Per pixel, in time: cubic Hermite on the two renders' log intensities and their time
  /// derivatives. Any scene; right over a pixel or so of image motion between renders.
  hermite,
  /// By reprojecting both renders over the ground plane to the pose in between (`KeyframeWarp`):
  /// right in its geometry however far apart the renders are, for a flat world (no buildings).
  warp,
};
Interpolation parse_interpolation(std::string_view name);
std::string_view to_string(Interpolation i) noexcept;

/// Where the event camera's pixels stand when the flight begins.
enum class SensorStart {
  /// Each at the first image's level: a sensor switched on over that image. An ideal pixel's
  /// references stay on a lattice of thresholds from there, so its events keep an image of
  /// that ground: until the ground has moved past its texture's scale the flow reads short, over
  /// sparse ground for the whole flight (`EventCameraConfig::settled_start`).
  first_image,
  /// Each between two of its events at a random point (its lattice's offset white), after
  /// watching the ground it would have passed over before the flight: a sensor that has been
  /// recording for minutes, whose threshold mismatch and reset noise have long since scattered
  /// its lattice. Over sparse, low-contrast ground its events are then far less coherent from
  /// one slice to the next.
  settled,
  /// Each at the level of other ground (the flight's first view 1 km away), then after watching
  /// the ground it would have passed over, as `settled`: an ideal sensor switched on elsewhere,
  /// whose lattice has the structure of a scene but not of this ground.
  elsewhere,
};
SensorStart parse_sensor_start(std::string_view name);
std::string_view to_string(SensorStart s) noexcept;

/// FlightSimulator's parameters.
struct FlightSimulatorConfig {
  Scenario scenario = Scenario::mission;
  double duration_s = 0;  ///< 0: the scenario's own length from `start_s`
  /// The flight begins this far into the scenario, s: in its bank, mid-descent, low over the
  /// ground. The events, logs and truth still start at the flight's start.
  double start_s = 0;
  std::uint64_t seed = 1;
  cv::Size resolution{640, 480};
  /// Lens: horizontal field of view, degrees. The default 71.6 degrees is a 4 mm lens on the
  /// DVXplorer Micro's 9 um pixels (fx = fy = 444 px at 640x480).
  double horizontal_fov_deg = 71.6;
  double tilt_deg = 45;
  std::array<double, 5> distortion{};  ///< k1 k2 p1 p2 k3 of the simulated lens
  Sensitivity sensitivity = Sensitivity::medium;
  SensorStart sensor_start = SensorStart::first_image;
  /// settled, elsewhere: before the flight the sensor watches the ground its first state would have passed
  /// over at constant velocity, until the image has moved this far, px (its events dropped), so
  /// that pixels near a threshold have fired as they would have in flight. >= 0.
  double settle_px = 64;
  int efps = 1000;  ///< 0: continuous timestamps
  double lux = 1000;
  std::optional<std::filesystem::path> texture;
  double texture_metres_per_pixel = 0.05;
  int buildings = 0;  ///< box buildings beside the flight path
  Eigen::Vector3d wind_ned = Eigen::Vector3d::Zero();
  /// Horizontal gusts on top of `wind_ned`, root-mean-square per component, m/s (see
  /// `Trajectory::gust`); drawn from `seed`.
  double gust_mps = 0;
  /// The airframe's angle of attack, degrees: its nose points this far above its path through
  /// the air (a real one cruises at 2-5).
  double angle_of_attack_deg = 3.0;
  /// The air's angle to the body's x-z plane, degrees, |b| < 20, positive with the air from the
  /// right (`Trajectory::Config::sideslip_deg`).
  double sideslip_deg = 0;
  /// 1: coordinated turns; 0: the body keeps its pitch in the bank, so the angle of attack
  /// becomes a sideslip there; between, a slerp (`Trajectory::Config::turn_coordination`).
  double turn_coordination = 1;
  double max_step_px = 0.5;  ///< image motion allowed between two images the event camera sees
  /// Image motion allowed between two rendered images: 0 (the default) or max_step_px .. 64
  /// max_step_px; renders are a whole number of image steps apart, at most this. The images
  /// between are interpolated per pixel (cubic Hermite on the rendered log intensities and their
  /// time derivatives) at a tenth of a render's cost. 0 or max_step_px renders every image.
  /// Against a converged simulation (every 0.125 px rendered), at 320x240 on the mission's first
  /// 2 s (seed 3): rendering every 0.5 px misses 4.5 % of the events, and 17.8 % of the counts
  /// per pixel, polarity and 5 ms differ; max_step_px 0.25 with keyframe_px 1 runs about 1.3
  /// times as fast and misses 3.9 %, but 20.4 % differ (at 160x120: 5.7 % and 28.9 % against
  /// 6.5 % and 24.1 %): the interpolation's small errors move the crossings of slowly changing
  /// pixels.
  double keyframe_px = 0;
  /// How the images between renders are made. `warp` with keyframe_px 8 and max_step_px 0.5 is
  /// slower than rendering every image (0.6-0.9 times as fast: the render's vector kernel costs
  /// less than the reprojection; see docs/performance.md, "The warp").
  Interpolation interpolation = Interpolation::hermite;
  /// Rendering by bands of 16 rows: a band whose own image moves slowly (the far ground near the
  /// top of a tilted camera moves a few times slower than the near ground below) is rendered
  /// only as often as its motion from one of its renders to the next stays within max_step_px,
  /// at most band_stride images apart; its images between are linear blends in time of the two,
  /// which the event camera's linear model sees as one step. 1..64; above 1 only with
  /// keyframe_px = max_step_px and the Hermite interpolation. 1 renders every row of every image.
  int band_stride = 1;
  std::int64_t min_step_us = 20;
  std::int64_t max_step_us = 5'000;  ///< of the images the event camera sees
  // Other sensors
  double imu_rate_hz = 800, gyro_noise = 0.003, accel_noise = 0.05;  ///< rad/s, m/s^2 per sample
  double gyro_bias_sigma = 0.002;  ///< a constant bias per axis drawn with this spread, rad/s
  double telemetry_rate_hz = 50, airspeed_noise = 0.3, attitude_noise_deg = 0.2;
  /// The telemetry's ground velocity (vn, ve, vd, and the ground speed from them) errs by this
  /// much per axis, m/s, wandering with `gps_velocity_correlation_s` (a first-order Gauss-Markov
  /// process): a receiver's or an EKF's velocity drifts over seconds, and white noise would
  /// average out over slices that a real log's error does not.
  double gps_velocity_noise = 0.1;
  double gps_velocity_correlation_s = 2;
  double truth_rate_hz = 10, truth_noise = 0.02;
};

/// Changes whenever the events made for a given config change: results cached by a config
/// (a study's cells) are stale across versions.
// 3: the telemetry has the ground velocity; 4: its error wanders (and the ground speed's with it);
// 5: flat ground rendered in float (within 2e-4 of the double shading in log intensity);
// 6: with keyframe_px, the rendered images' time derivatives in float too; 7: the camera file
// says the calibration is exact (focal_length_sigma and tilt_sigma_deg 0).
inline constexpr int simulator_version = 7;

/// What a run produced so far.
struct SimulationSummary {
  std::int64_t events = 0;
  std::int64_t steps = 0;    ///< images the event camera saw
  std::int64_t renders = 0;  ///< of them rendered; the others interpolated
  /// With `Interpolation::warp`: of the interpolated images' pixels, the fraction rendered
  /// (sky, image edges the renders did not see).
  double warp_rendered_fraction = 0;
  /// With `band_stride` above 1: of the images' rows, the fraction rendered.
  double band_rendered_fraction = 0;
  double simulated_s = 0;  ///< flight time covered by the events handed out
  double wall_s = 0;       ///< since construction
};

/// About how many bytes a FlightSimulator of `config` holds: its per-pixel buffers (the renderer's
/// rays, the renders and their time derivatives, the image between, the event camera's levels,
/// thresholds and firing times, and a step's events at one per pixel, twice), which grow with
/// the resolution where the rest does not.
std::uint64_t simulator_memory_bytes(const FlightSimulatorConfig& config);

/// The memory this process may use, bytes: the machine's physical memory (sysconf), or less
/// where an address-space limit (RLIMIT_AS) says so; 0 where neither can be read.
std::uint64_t usable_memory_bytes();

/// Throws `ConfigError` ("simulate: WxH needs about N GiB, this machine has M GiB") where
/// `simulator_memory_bytes(config)` exceeds `available` bytes (0: not known, nothing checked):
/// refused before anything is allocated, rather than ended by std::bad_alloc half-way.
void check_simulator_memory(const FlightSimulatorConfig& config, std::uint64_t available);

/// The camera model the simulator uses for `config`.
CameraModel simulated_camera(const FlightSimulatorConfig& config);

class GroundTexture;
class SceneRenderer;
class KeyframeWarp;

/// Renders the scene along the trajectory and turns the images into events.
///
/// The event camera sees images at most `max_step_px` of image motion apart. The renderer draws
/// one every `keyframe_px`, with the time derivative of each pixel; the images between are
/// cubic Hermite interpolations of the two around them, which follow a texture detail passing a
/// pixel between two renders where a linear blend would cut it off; with `Interpolation::warp`
/// they are both renders reprojected to the pose in between (`KeyframeWarp`). Each `read` hands out the
/// events of one image step, in time order. The IMU, telemetry and
/// ground-truth logs are sampled from the same trajectory at construction, with their own
/// random streams, so they do not depend on how far the events have been read.
/// Deterministic for a given seed and config, whatever the thread count. Timestamps start
/// at 1 s, as a camera clock would not start at zero.
class FlightSimulator final : public EventSource {
public:
  using Config = FlightSimulatorConfig;

  /// Validates the config (its memory against `usable_memory_bytes()` too) and builds the scene;
  /// throws `ConfigError`, or `InputError` for an unreadable texture image. Memory that runs out
  /// all the same (a limit sysconf does not see) is a `ConfigError` with the figure, here and in
  /// `read`, not a std::bad_alloc.
  explicit FlightSimulator(Config config);
  ~FlightSimulator() override;
  FlightSimulator(const FlightSimulator&) = delete;
  FlightSimulator& operator=(const FlightSimulator&) = delete;

  /// The events of the next rendered step (replaces `batch`; may be empty); false after the
  /// last step.
  bool read(EventBuffer& batch) override;

  const CameraModel& camera() const noexcept { return camera_; }
  /// IMU (body frame, with bias and noise), telemetry and ground truth of the whole flight.
  const FlightLogs& logs() const noexcept { return logs_; }
  /// The flight's true motion, on the flight's time (0 at its first event's step, 1 s on the
  /// events' clock).
  const Trajectory& trajectory() const noexcept { return *trajectory_; }
  /// The body's pose in the z-up world (`zup_pose`) every 1 / `rate_hz` s of the flight, both
  /// ends included, on the events' clock: what a motion-capture system records as ground truth
  /// (a dataset's). Throws `ConfigError` unless 0 < rate_hz <= 10,000.
  std::vector<PoseSample> poses_zup(double rate_hz) const;
  /// The log-intensity image (CV_32F) the event camera saw at the last `read`, or at the start;
  /// valid until the next `read`.
  const cv::Mat& last_image() const noexcept { return *seen_; }
  /// Fraction of the flight whose events have been handed out, 0..1.
  double progress() const noexcept;
  SimulationSummary summary() const;

private:
  /// A rendered image with the time derivative of each pixel's log intensity.
  struct Keyframe {
    std::int64_t t_us = 0;  // from the flight's start
    cv::Mat log_image, log_rate;
    Eigen::Matrix3d R_world_cam;
    Eigen::Vector3d position;
    Eigen::Vector3d velocity, angular_velocity;  // the camera's, for the rates
  };
  void build();                                                 // the scene, the sensor and the logs
  void settle();                                                // the sensor's history before the flight
  Eigen::Matrix3d camera_attitude(const FlightState& s) const;  // R_world_cam in that state
  void make_logs();
  using Pose = std::pair<Eigen::Matrix3d, Eigen::Vector3d>;  // R_world_cam, position
  Pose pose_at(std::int64_t t_us) const;
  // How far the scene point seen at normalised (u, v) from `a` moves in the image at `b`, px;
  // +inf behind the camera.
  double probe_motion_px(const Pose& a, const Pose& b, double u, double v) const;
  double step_us(std::int64_t t_us) const;  // the length of a step from t_us, from the image motion
  // The event camera's next image, its rows made by `fill` as the camera reaches them.
  void show(const cv::Mat& log_image, EventBuffer& batch, const EventCamera::RowFill& fill);
  void step_keyframes(EventBuffer& batch);  // one image: rendered, or interpolated between renders
  // band_stride > 1: the next epoch's image times and each band's renders; one image of it.
  static constexpr int band_rows = 16;
  void start_band_epoch();
  void step_bands(EventBuffer& batch);
  // Rows [y0, y1)'s largest image motion from epoch image a to b, px.
  double band_motion_px(int y0, int y1, std::size_t a, std::size_t b) const;
  // Rows `rows` of image j of the epoch, all in band `band`: rendered, blended or copied.
  void make_band_rows(int j, std::size_t band, cv::Range rows);
  bool renders_rates() const { return config_.keyframe_px > config_.max_step_px && !warp_; }  // for Hermite
  void place(std::int64_t t_us, Keyframe& key);           // key's time and pose, its images allocated
  void render_rows(Keyframe& key, cv::Range rows) const;  // of a placed key
  void render(std::int64_t t_us, Keyframe& key);
  // log_image_ at fraction s of the way from key_a_ to key_b_, at t_us_: reprojected, or (rows)
  // Hermite-interpolated.
  void warp(double s);
  void interpolate_rows(double s, cv::Range rows);

  Config config_;
  CameraModel camera_;
  std::unique_ptr<Trajectory> trajectory_;
  std::unique_ptr<GroundTexture> texture_;
  std::unique_ptr<SceneRenderer> renderer_;
  std::unique_ptr<KeyframeWarp> warp_;  // with Interpolation::warp
  std::unique_ptr<EventCamera> sensor_;
  FlightLogs logs_;
  Stopwatch wall_;  // since construction
  std::int64_t end_us_ = 0;
  std::int64_t t_us_ = 0;                                 // simulated so far, from the flight's start
  Keyframe key_a_, key_b_;                                // the renders around t_us_
  int substeps_ = 1, substep_ = 1;                        // images from key_a_ to key_b_, and how many were seen
  std::int64_t images_begin_us_ = 0, images_end_us_ = 0;  // the times of those images: (begin, end]
  cv::Mat log_image_;
  const cv::Mat* seen_ = nullptr;               // what the event camera saw last
  std::vector<std::int64_t> epoch_us_;          // band_stride > 1: this epoch's image times, [0] its start
  std::vector<Pose> epoch_poses_;               // at each of those times
  std::vector<std::vector<int>> band_renders_;  // per band: the epoch's images it renders, from 0
  std::vector<std::size_t> band_segment_;       // per band: the stretch between renders the image is in
  std::int64_t rendered_rows_ = 0;              // by bands, since the first image
  SimulationSummary summary_;
};

}  // namespace evalt::sim
