#pragma once
/// @file
/// One slice, synchronously: flow -> derotation -> altitude -> filter -> window decision
/// (thesis figure 4.1 from the edge image on).

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "evalt/altitude/altitude_estimator.hpp"
#include "evalt/altitude/altitude_filter.hpp"
#include "evalt/core/job_runner.hpp"
#include "evalt/flow/sparse_flow.hpp"
#include "evalt/geometry/derotation.hpp"
#include "evalt/pipeline/pipeline_config.hpp"
#include "evalt/pipeline/sensor_sync.hpp"
#include "evalt/pipeline/slice_result.hpp"
#include "evalt/slicing/pi_adaptive_slicer.hpp"
#include "evalt/slicing/slicer.hpp"

namespace evalt {

/// What the estimator needs of one slice besides its edge image.
struct SliceInput {
  SliceEnd slice;  ///< interval and event count
  /// Of the slice's events, those the edge image holds (load shedding); empty: all. How sparse
  /// the image is, and so whether it is estimated from, is judged on these.
  std::optional<std::size_t> events_used;
  SensorReading<CameraRotation> rotation;  ///< from the previous slice's mid-time to this one's
  /// At the middle of the flow's interval (the previous slice's mid-time to this one's), or
  /// at this slice's mid-time for the first.
  SensorReading<TelemetrySample> flight_state;
  /// At this slice's mid-time, the rotation's end: the gyro's bias is learnt against its attitude.
  SensorReading<TelemetrySample> attitude_at_end;
};

/// The estimator's verdict on one slice.
struct SliceOutcome {
  SliceResult result;  ///< timing fields of the slicing side (accumulate_ms, process_ms, slack_ms) left 0
  /// The adaptive slicer's window for the next slice to begin; empty: keep the current one
  /// (adaptive slicing off, or no derotated flow to judge by).
  std::optional<std::int64_t> next_window_us;
};

/// Runs the per-slice stages on consecutive edge images. It keeps what spans slices (the
/// previous pyramid and corners, the filter's state, the controller's integral), so slices
/// must come in order; it owns no thread (a `JobRunner` may run corner detection beside
/// tracking). Gaps are never filled with stale data: a slice without the sensor data it needs
/// gets a `SkipReason` and no raw estimate, and the filter says whether it held.
class SliceEstimator final {
public:
  /// `config` is prepared for `camera` here (`prepared_for`); throws `ConfigError`.
  SliceEstimator(const PipelineConfig& config, const CameraModel& camera);

  /// Processes `edges` (CV_8UC1, the camera's size) of the slice `input.slice`, with its
  /// `event_times` when the flow rescales by them (`tracker.local_event_times`; see
  /// `SparseFlow::process`, which swaps them with the previous slice's).
  SliceOutcome process(const cv::Mat& edges, const SliceInput& input, JobRunner* runner = nullptr,
                       EventTimeImage* event_times = nullptr);

  /// The most corners the next slices find (load shedding lowers it when the flow alone
  /// overruns the window; see `ShedController`).
  void set_corner_budget(int n) noexcept { flow_.set_corner_budget(n); }
  int corner_budget() const noexcept { return flow_.corner_budget(); }
  /// The flow's binning from the next slice on (1 or 2; load shedding bins when a slow core's
  /// flow cannot afford the sensor's pixels). A change starts the flow afresh: the next slice
  /// is a `first_slice` again.
  void set_binning(int factor) {
    if (factor != flow_.binning()) processed_any_ = false;
    flow_.set_binning(factor);
  }

  /// The last slice's flow (every tracked feature), the indices that passed the filter, and
  /// their derotated versions.
  const FlowField& flow() const noexcept { return flow_field_; }
  const std::vector<std::uint32_t>& kept() const noexcept { return kept_; }
  const DerotatedFlow& derotated() const noexcept { return derotated_; }
  const PipelineConfig& config() const noexcept { return config_; }

private:
  /// The velocity for this slice's estimate, from the configured source, and what it used.
  VelocitySource choose_velocity(std::int64_t t_us, const TelemetrySample& state, FlightState& flight);
  /// This slice's own direction of travel from the flow, with its sigma (the fit's, scaled,
  /// with the part its vectors share), and whether the slice may be judged by it at all (enough
  /// flow, a bank no steeper than the limit; the fit is skipped otherwise).
  struct SliceDirection {
    TravelDirection fit;
    double sigma_deg = 180;
    bool usable = false;
  };
  SliceDirection slice_direction(const TelemetrySample& state);
  /// For a slice without an estimate, the aircraft's vertical rate and its sigma: the GPS's
  /// vertical velocity, else the velocity the last estimate used scaled by the airspeed (the
  /// airspeed along the nose before any) with what the speed's, the direction's and the
  /// attitude's errors make of it (none under 1 m/s of airspeed).
  std::optional<VerticalRate> telemetry_rate(const TelemetrySample& state) const;

  PipelineConfig config_;
  PIAdaptiveSlicer adaptive_;
  SparseFlow flow_;
  std::unique_ptr<Derotator> derotator_;
  AltitudeEstimator estimator_;
  AltitudeFilter filter_;
  FocusOfExpansion direction_;
  GroundPlaneMotion ground_plane_;
  TravelDirectionCalibration calibration_;
  GyroBiasEstimator gyro_bias_;
  Eigen::Matrix3d R_body_cam_;  // the camera's mounting
  // The velocity in the body frame the last estimate used, the airspeed then, and the sigma
  // of its direction
  std::optional<Eigen::Vector3d> last_velocity_body_;
  double last_airspeed_ = 1, last_direction_sigma_deg_ = 0;
  Eigen::Matrix3d R_imu_cam_;  // camera-frame vectors into the IMU's
  bool processed_any_ = false;
  FlowField flow_field_;
  std::vector<std::uint32_t> kept_;
  DerotatedFlow derotated_;
};

}  // namespace evalt
