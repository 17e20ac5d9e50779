#pragma once
/// @file
/// The whole method as one streaming type: events, IMU and telemetry in; one altitude result
/// per slice out (thesis chapter 4, figure 4.1).

#include <functional>
#include <memory>
#include <span>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "evalt/core/event.hpp"
#include "evalt/core/samples.hpp"
#include "evalt/flow/flow_field.hpp"
#include "evalt/geometry/camera_model.hpp"
#include "evalt/geometry/derotation.hpp"
#include "evalt/pipeline/pipeline_config.hpp"
#include "evalt/pipeline/slice_result.hpp"

namespace evalt {

/// Slicer -> EdgeAccumulator -> [SliceEstimator: GradientScoredFast -> PyrLK -> FlowFilter ->
/// derotation -> AltitudeEstimator -> AltitudeFilter], with PIAdaptiveSlicer driving the
/// window and SensorSync supplying the IMU and telemetry.
///
/// Push the three sources as they arrive, in any order between them within
/// `config.sensors.max_lag_us`; each is ordered by time within itself. A slice is processed
/// once the IMU and telemetry cover it, and its result goes to the callback. Gaps are never
/// filled with stale data: a slice without the data it needs reports why and has no raw
/// estimate. Displacements become velocities over the interval between the two slices'
/// mid-times.
///
/// This type is the scheduler: besides the readers' decoding threads (`io_threads`), its
/// threads (and its ThreadedJobRunner's) are the only ones in the library; every stage is
/// synchronous. Events are
/// accumulated as they are pushed (a slice is never gathered into one buffer), and with
/// `config.threads` the per-slice stages run on a worker thread beside the accumulation of
/// the next slice, and corner detection beside tracking.
/// @warning With `threads.accumulate_beside_flow` the callback runs on the worker thread,
/// one slice at a time and in order; `finish` returns after the last callback.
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

  /// The config as run (`prepared_for` the camera).
  const PipelineConfig& config() const noexcept;
  /// The edge image and flow of the slice being reported, for visualisation (valid in the
  /// callback).
  const cv::Mat& edge_image() const noexcept;
  const FlowField& flow() const noexcept;
  const std::vector<std::uint32_t>& kept() const noexcept;
  /// The kept vectors with the rotation removed (valid in the callback).
  const DerotatedFlow& derotated() const noexcept;

private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace evalt
