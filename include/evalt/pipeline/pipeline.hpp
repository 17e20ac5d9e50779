#pragma once
/// @file
/// The whole method as one streaming type: events, IMU and telemetry in; one altitude result
/// per slice out (thesis chapter 4, figure 4.1).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string_view>

#include "evalt/accumulation/edge_accumulator.hpp"
#include "evalt/altitude/altitude_estimator.hpp"
#include "evalt/altitude/altitude_filter.hpp"
#include "evalt/core/event.hpp"
#include "evalt/core/samples.hpp"
#include "evalt/flow/sparse_flow.hpp"
#include "evalt/geometry/camera_model.hpp"
#include "evalt/geometry/derotation.hpp"
#include "evalt/slicing/pi_adaptive_slicer.hpp"
#include "evalt/slicing/slicer.hpp"

namespace evalt {

/// Every stage's parameters; the defaults are the thesis' values (data/config.yaml lists them).
struct PipelineConfig {
  /// Slicing. `slicer.window_us` is the fixed window when adaptive slicing is off.
  SlicerConfig slicer = {};
  bool adaptive_slicing = true;
  PIAdaptiveSlicerConfig adaptive = {};
  EdgeAccumulatorConfig accumulator = {};  ///< its resolution is taken from the camera
  /// LK with a 21x21 window and 4 levels, not the thesis' 50x50 and 5: on the simulated mission
  /// (320x240) the MRE fell from 5.1 % to 3.8 % and on the landing from 7.0 % to 5.1 %, at a
  /// third of the cost. With the adaptive slicer holding the flow near 7 px a large window
  /// only mixes in more perspective variation; 4 levels still reach past the 60 px filter cap.
  SparseFlowConfig flow = {.tracker = {.window = {21, 21}, .levels = 4}};
  DerotationMethod derotation = DerotationMethod::spherical;
  /// Its tilt is taken from the camera. Aggregation: the median, not the thesis' mean: on the
  /// simulated landing the mean's heavy tail gave 31 % MRE against 13 % (low-pass filter).
  AltitudeEstimatorConfig altitude = {};
  /// The Kalman mode, not the thesis' low-pass: the low-pass lags a descent by v / K, which
  /// doubled the error near the ground (simulated landing: 13 % MRE against 7 %).
  AltitudeFilterConfig filter = {.mode = AltitudeFilterMode::kalman};
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();  ///< rad/s, IMU frame
  /// Use telemetry ground speed instead of airspeed when the log has it.
  bool use_groundspeed = false;
  /// How long events wait for IMU and telemetry to catch up before they are processed anyway
  /// (and their slices get no estimate), microseconds.
  std::int64_t max_sensor_lag_us = 500'000;
  /// Run flow, derotation and estimation of slice i in a worker thread while the caller's
  /// thread accumulates slice i + 1, so that the per-event and the per-slice costs overlap on
  /// two cores. Results equal the sequential run's for fixed windows; with adaptive slicing
  /// the window reacts one slice later (slice i - 1's flow sets slice i + 1's window), since
  /// slice i's flow is not known yet when slice i + 1 begins.
  bool accumulate_beside_flow = false;
  /// With `accumulate_beside_flow`: once the worker is done with the previous slice, it takes
  /// half of every pushed batch of at least this many events into its own image, merged at the
  /// slice's end (count encoding only; same image whatever the split). 0: never.
  std::size_t split_accumulation_from = 100'000;
};

/// Sets the schedule for `threads` cores (>= 1): 1 sequential; 2 accumulation beside flow;
/// 3 or more also FAST beside LK. OpenCV's own threads (LK) are the caller's to set, to
/// `opencv_threads_for(threads)`.
void set_threads(PipelineConfig& config, int threads);
/// OpenCV's share of `threads` cores: the back half's, one less than all (at least 1).
int opencv_threads_for(int threads) noexcept;

/// Loads a pipeline config YAML (OpenCV FileStorage; every key optional, see data/config.yaml).
/// Throws `InputError` naming the file and the key.
PipelineConfig read_pipeline_config(const std::filesystem::path& path);

/// What the pipeline made of one slice.
struct SliceResult {
  std::int64_t t_us = 0;        ///< the slice's mid-time
  std::int64_t window_us = 0;   ///< the slice's length
  std::size_t events = 0;
  std::size_t features = 0;     ///< corners tracked into this slice (from the previous one)
  std::size_t vectors = 0;      ///< flow vectors that passed the filter
  std::optional<double> altitude_raw_m;
  std::optional<double> altitude_m;  ///< filtered; held from the last estimate when `held`
  bool held = false;
  double mean_flow_px = 0;      ///< mean derotated displacement
  /// Empty when an estimate was made; else why not ("first slice", "no events", "no features",
  /// "no vectors", "no imu", "no telemetry", "unobservable").
  std::string_view skip_reason;
  /// Time spent on this slice: accumulation plus everything after it. With
  /// `accumulate_beside_flow` the two parts run on different threads, overlapping other slices.
  double process_ms = 0;
  double slack_ms = 0;          ///< window - process time; negative: behind real time
  double accumulate_ms = 0, detect_ms = 0, pyramid_ms = 0, track_ms = 0, derotate_ms = 0, estimate_ms = 0;
};

/// Slicer -> EdgeAccumulator -> GradientScoredFast -> PyrLK -> FlowFilter -> derotation ->
/// AltitudeEstimator -> AltitudeFilter, with PIAdaptiveSlicer driving the window.
///
/// Push the three sources as they arrive, in any order between them within
/// `max_sensor_lag_us`; each is ordered by time within itself. A slice is processed once the
/// IMU and telemetry cover it, and its result goes to the callback. Gaps are never filled with
/// stale data: a slice without the data it needs reports why and has no raw estimate.
/// Displacements become velocities over the interval between the two slices' mid-times.
///
/// Events are accumulated as they are pushed (a slice is never gathered into one buffer).
/// With `accumulate_beside_flow` the callback runs on the pipeline's worker thread, one slice
/// at a time and in order; `finish` returns after the last callback.
class Pipeline final {
public:
  using Callback = std::function<void(const SliceResult&)>;

  /// Validates everything; throws `ConfigError`.
  Pipeline(PipelineConfig config, const CameraModel& camera, Callback on_slice);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  void push_events(EventView events);
  void push_imu(std::span<const ImuSample> samples);
  void push_telemetry(std::span<const TelemetrySample> samples);
  /// End of all streams: processes what is left.
  void finish();

  const PipelineConfig& config() const noexcept;
  /// The edge image and flow of the slice being reported, for visualisation (valid in the
  /// callback).
  const cv::Mat& edge_image() const noexcept;
  const FlowField& flow() const noexcept;
  const std::vector<std::uint32_t>& kept() const noexcept;

private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace evalt
