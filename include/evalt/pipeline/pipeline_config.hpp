#pragma once
/// @file
/// Every stage's parameters for the whole method, one block per stage (data/config.yaml lists
/// them all with their defaults), and the schedule's choices.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "evalt/accumulation/edge_accumulator.hpp"
#include "evalt/accumulation/event_sampler.hpp"
#include "evalt/accumulation/shed_controller.hpp"
#include "evalt/altitude/altitude_estimator.hpp"
#include "evalt/altitude/altitude_filter.hpp"
#include "evalt/altitude/focus_of_expansion.hpp"
#include "evalt/altitude/ground_plane_motion.hpp"
#include "evalt/altitude/travel_direction_calibration.hpp"
#include "evalt/core/velocity_source.hpp"
#include "evalt/flow/sparse_flow.hpp"
#include "evalt/geometry/camera_model.hpp"
#include "evalt/geometry/derotation.hpp"
#include "evalt/geometry/gyro_bias_estimator.hpp"
#include "evalt/pipeline/sensor_sync.hpp"
#include "evalt/slicing/pi_adaptive_slicer.hpp"
#include "evalt/slicing/slicer.hpp"

namespace evalt {

/// How the pipeline's scheduler spreads one stream over threads. Results do not depend on it,
/// except that with `accumulate_beside_flow` the adaptive window reacts one slice later.
struct PipelineThreads {
  /// Run flow, derotation and estimation of slice i in a worker thread while the caller's
  /// thread accumulates slice i + 1, so that the per-event and the per-slice costs overlap on
  /// two cores. Results equal the sequential run's for fixed windows; with adaptive slicing
  /// the window reacts one slice later (slice i - 1's flow sets slice i + 1's window), since
  /// slice i's flow is not known yet when slice i + 1 begins.
  bool accumulate_beside_flow = false;
  /// Detect corners on slice i in another thread while slice i - 1's corners are tracked into
  /// it (the thesis' FAST beside LK, about 25 % faster on a Pi 5). Identical results.
  bool detect_beside_track = false;
  /// With `accumulate_beside_flow`: pushed batches of at least this many events (count
  /// encoding only) are shared with the worker whenever it is free of the previous slice's flow:
  /// both threads take chunks of 32 Ki events in turn, each into its own image, merged at the
  /// slice's end; the worker joins a batch under way as soon as its flow is done. Same image
  /// whatever the split. 0: never.
  std::size_t split_accumulation_from = 100'000;
};

/// The whole method's parameters; the defaults are the thesis' values except where a
/// measurement said otherwise (each such field says why).
/// Changes whenever a default of the pipeline changes what it makes of the same input: results
/// cached by config overrides (a study's cells) are stale across versions. 2: the robust
/// output filter and the velocity from the ground and the flow; 3: the flow direction's shared
/// sigma; 4: the output's sigma calibrated (ground velocity 0.1 m/s, shared 1 %); 5: the
/// altitude of the slice's mid-time (the flow's depth carried forward by the descent); 6: the
/// direction of travel fitted on the flow across its planes and calibrated over the slices; 7:
/// the sigma's model-error budget and the output filter's consistency check (which also sets
/// its gate); 8: with a known direction, features of short flow weighed down in the median; 9:
/// the direction of travel learnt in banks up to 36 degrees, not 20; 10: the gyro's bias in the
/// sigma's model-error budget (the estimates are 9's); 11: the gyro's bias learnt against the
/// telemetry's attitude; 12: the learnt bias' covariance in the budget, and a span's error growing
/// with its rotation; 13: no estimate from slices under 0.01 events per pixel, and LK's error on
/// sparse slices in the budget; 14: with the ground velocity, its direction and the slice's
/// flow's weighed by their sigmas; 15: with a known direction, tracks turned from the flow it
/// predicts dropped; 16: before the calibration starts, a slice's own direction used when it
/// is as sure as the nose, and tracks under 0.5 px against the predicted flow kept; 17: each
/// flow vector rescaled to the slices' mid-times by the mean event time about its ends; 18: a
/// slice without an estimate corrects the output filter's rate by the aircraft's vertical rate.
inline constexpr int pipeline_version = 18;

/// How a slice's direction of travel is fitted to its flow.
enum class DirectionFit {
  ground_plane,        ///< the velocity over the altitude, over ground whose plane the attitude gives
  focus_of_expansion,  ///< the focus of expansion, every feature at its own depth
};

inline constexpr EnumName<DirectionFit> direction_fit_names[] = {
    {DirectionFit::ground_plane, "ground-plane"},
    {DirectionFit::focus_of_expansion, "focus-of-expansion"},
};

constexpr std::string_view to_string(DirectionFit f) noexcept { return enum_name(direction_fit_names, f); }
/// "ground-plane" or "focus-of-expansion"; throws `ConfigError` otherwise.
inline DirectionFit parse_direction_fit(std::string_view name) {
  return parse_enum(direction_fit_names, name, "direction fit");
}

/// Where each slice's velocity comes from (`evalt/core/velocity_source.hpp`).
struct VelocityConfig {
  VelocitySourceChoice source = VelocitySourceChoice::automatic;
  /// The telemetry's ground velocity error per axis, m/s (a GPS receiver's: 0.05-0.2; 0.1, as
  /// the simulator's, which wanders over seconds as a receiver's or an EKF's does). Slices share
  /// it, so it is part of the output's sigma floor too.
  double ground_velocity_sigma_mps = 0.1;
  /// With the ground velocity (`source` automatic), turn its direction towards this slice's own
  /// direction of travel from the flow, each weighed by its sigma (the flow's as for learning:
  /// scaled, with the shared part; only where the slice could be learnt from, and the two within
  /// `calibration.gate_sigma` of their difference). The GPS's errs by about half a degree; on
  /// approaches at 3 m the flow's erred 0.11-0.14 degrees in the median slice, and the robustness
  /// suite's worst flight went from 2.52 to 1.59 %. Doubling the flow's sigma here lost on both
  /// robustness suites.
  bool fuse_flow_direction = true;
  /// The error all of a slice's vectors share in the direction of travel, degrees per axis, in
  /// quadrature with the fit's standard error: chiefly the gyro's noise over the slice left in
  /// the derotated flow. 0.3: on six simulated flights (320x240 to 640x480, cruise, bank,
  /// landing, gusts) the fit's error alone covered 84 % of the errors at 3 sigma, with this 97 %
  /// (a two-dimensional normal: 99 %).
  double direction_shared_sigma_deg = 0.3;
  /// The fit's standard error treats its vectors as independent, and LK's errors on nearby
  /// features are not: the factor that makes it cover a slice's real scatter. 2.5: on a 30 s
  /// s-turn over a real photograph (320x240, 2 degrees of angle of attack, skidding), the
  /// slices' angles of attack scattered 2.5 times as far as the fit's sigma said (their
  /// sideslips as far as it said).
  double direction_sigma_scale = 2.5;
  /// A slice's direction of travel from the flow is learnt from only when its sigma (the fit's,
  /// scaled, with the shared one) is at most this, degrees.
  double max_direction_sigma_deg = 5;
  /// Nor unless the slice's mean derotated flow is at least this, pixels: on a pixel or two
  /// of flow LK's directions are biased, which no sigma of the fit shows (the bundled 160x120
  /// flight read 7 % high along its learnt direction, 5 % along the nose).
  double direction_min_flow_px = 2;
  /// Nor in a bank steeper than this, degrees. Learnt in 35 degree banks over four photographs,
  /// on the nose, every flight gained (`data/studies/banks.yaml`). In 40 and 45 degree banks the
  /// learnt angle of attack erred by 2.6-4.1 degrees on five of the seven flights there that
  /// learnt one: the camera's far side sees grazing ground, and few slices find a direction
  /// there. 20 learnt only in level flight, so a flight that starts in a bank flew on the nose.
  double direction_max_roll_deg = 36;
  /// Until the calibration has started (its first slices, or never where the air meets the
  /// body far outside its prior), a slice whose own direction is at least this sure, degrees,
  /// uses it; 0: the nose. 3 is the prior's angle of attack: no less sure than the nose. On
  /// a copy of the outside suite never run before (seeds 701-717), 3 took the skidding starts in
  /// a bank from 1.6-3.6 % to 1.2-3.2 % and one landing from 6.5 to 9.3 %; 9 flights gained,
  /// 3 lost. 4 took a landing of the seed-401 copy to 16.5 %.
  double own_direction_sigma_deg = 3;
  /// The fit of a slice's direction. The focus of expansion uses only where each vector
  /// points; the ground plane also uses how long it is, which pins the direction down better
  /// where LK's lengths are right and biases it where they are not. On the outside suite the
  /// ground plane calibrated a skidding 35 degree bank over the road photograph to within
  /// 0.2 degrees (the focus: 0.8), but over the magnified meadow, where LK reads long flow short,
  /// it took the four landings to 2 m from 8.1-12.7 % to 11.1-17.6 %. So the focus is the default.
  DirectionFit direction_fit = DirectionFit::focus_of_expansion;
  FocusOfExpansionConfig direction = {};
  /// The ground plane's fit: its vectors, rounds and residual as `direction`'s, its rays as
  /// the estimator's (`prepared_for` copies them).
  GroundPlaneMotionConfig ground_plane = {};
  /// The direction learnt over the slices (its angle of attack starts from
  /// `altitude.angle_of_attack_deg`, set by `prepared_for`).
  TravelDirectionCalibrationConfig calibration = {};
};

struct PipelineConfig {
  /// Slicing. `slicer.window_us` is the fixed window when adaptive slicing is off.
  SlicerConfig slicer = {};
  bool adaptive_slicing = true;
  PIAdaptiveSlicerConfig adaptive = {};
  EdgeAccumulatorConfig accumulator = {};  ///< its resolution is taken from the camera
  /// Load shedding (`accumulator.max_events_per_slice`): a slice accumulates at most
  /// `shedding.max_events` of its events, spread evenly over it; 0, the default, takes every
  /// event.
  EventSamplerConfig shedding = {};
  /// `accumulator.max_events_per_slice: auto`: the cap follows the measured cost of the last
  /// slices (`shed_control`), so results depend on the machine's timing.
  bool auto_shedding = false;
  ShedControllerConfig shed_control = {};
  /// LK with a 21x21 window and 4 levels, not the thesis' 50x50 and 5: on the simulated mission
  /// (320x240) the MRE fell from 5.1 % to 3.8 % and on the landing from 7.0 % to 5.1 %, at a
  /// third of the cost. With the adaptive slicer holding the flow near 7 px a large window
  /// only mixes in more perspective variation; 4 levels still reach past the 60 px filter cap.
  SparseFlowConfig flow = {.tracker = {.window = {21, 21}, .levels = 4}};
  DerotationMethod derotation = DerotationMethod::spherical;
  /// Its tilt is taken from the camera. Aggregation: the median, not the thesis' mean: on the
  /// simulated landing the mean's heavy tail gave 31 % MRE against 13 % (low-pass filter).
  AltitudeEstimatorConfig altitude = {};
  /// A slice with fewer events per pixel than this gets no estimate (its flow still steers the
  /// window), events per pixel, >= 0 (0: every slice). On 12 simulated flights the raw
  /// altitude's median error was +120 % under 0.0025 events per pixel, +50 % to 0.005, +27 % to
  /// 0.01, then +1.5 % (the four landings to 2 m over the magnified meadow: +14 %): LK's tracks
  /// on a few hundred events read long flow short. 0.01 took the outside suite's worst flight
  /// from 18.2 % to 12.7 % (coverage 96 % to 77 %); 0.02 cut more and measured worse.
  double min_event_density = 0.01;
  /// The robust mode, not the thesis' low-pass: the low-pass lags a descent by v / K, which
  /// doubled the error near the ground (simulated landing: 13 % MRE against 7 % for a Kalman
  /// filter), and a plain Kalman filter trusts a bad first slice or a run of sparse ones.
  AltitudeFilterConfig filter = {.mode = AltitudeFilterMode::robust};
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();  ///< rad/s, IMU frame
  /// What is left of the gyro's bias after `gyro_bias`, learnt against the telemetry's attitude.
  GyroBiasEstimatorConfig gyro_bias_estimation = {};
  /// Use telemetry ground speed instead of airspeed when the log has it (along the nose).
  bool use_groundspeed = false;
  VelocityConfig velocity = {};
  /// Waiting for and looking up the IMU and telemetry.
  SensorSyncConfig sensors = {};
  PipelineThreads threads = {};
};

/// `config` as the pipeline runs it with `camera`: the accumulator's resolution and the
/// estimator's tilt come from the camera, slices are time windows, and with adaptive slicing
/// the first window is the controller's initial one. Validates the camera (`ConfigError`).
PipelineConfig prepared_for(PipelineConfig config, const CameraModel& camera);

/// Sets the schedule for `threads` cores (>= 1): 1 sequential; 2 accumulation beside flow;
/// 3 or more also detection beside tracking. OpenCV's own threads (LK) are the caller's to
/// set, to `opencv_threads_for(threads)`.
void set_threads(PipelineConfig& config, int threads);
/// The cores the schedule of `config` keeps busy: 1, plus one for each thread it adds.
int threads_of(const PipelineConfig& config) noexcept;
/// OpenCV's share of `threads` cores: the back half's, one less than all (at least 1).
int opencv_threads_for(int threads) noexcept;
/// The threads that decode events (the calling thread counted) for `io_threads` asked beside a
/// pipeline of `pipeline_threads` on `cores` cores: at most the cores it leaves, plus the calling
/// thread, which decodes whatever no other thread has started. A third busy thread on 2 cores
/// takes its time from the flow, the longest chain. `cores` 0 (unknown): `io_threads`. At least
/// 1. `pipeline_threads` counts what a run asked for (`--threads`), OpenCV's share included.
int io_threads_beside(int io_threads, int pipeline_threads, unsigned cores) noexcept;

/// Loads a pipeline config YAML (every key optional, see data/config.yaml). Throws
/// `InputError` naming the file and the key.
PipelineConfig read_pipeline_config(const std::filesystem::path& path);
/// The same from YAML text (a study's variant), `name` standing for the file in messages.
PipelineConfig read_pipeline_config_text(std::string_view yaml, const std::string& name);

/// Whether `config` sheds load: a cap, or the automatic one.
bool sheds(const PipelineConfig& config) noexcept;

/// The settings a report records (windows, methods, LK, schedule, the cap), as a JSON object.
std::string settings_json(const PipelineConfig& config);

}  // namespace evalt
