#include "evalt/pipeline/slice_estimator.hpp"

#include "evalt/core/stopwatch.hpp"

namespace evalt {

SliceEstimator::SliceEstimator(const PipelineConfig& config, const CameraModel& camera)
    : config_(prepared_for(config, camera)),
      adaptive_(config_.adaptive),
      flow_(config_.flow),
      derotator_(make_derotator(config_.derotation, camera)),
      estimator_(config_.altitude),
      filter_(config_.filter) {}

SliceOutcome SliceEstimator::process(const cv::Mat& edges, const SliceInput& input, JobRunner* runner) {
  SliceOutcome out;
  SliceResult& r = out.result;
  r.t_us = input.slice.mid_time();
  r.window_us = input.slice.duration();
  r.events = input.slice.events;

  const bool have_flow = flow_.process(edges, r.t_us, flow_field_, kept_, runner);
  const SparseFlowTiming& ft = flow_.last_timing();
  r.detect_ms = ft.detect_ms;
  r.pyramid_ms = ft.pyramid_ms;
  r.track_ms = ft.track_ms + ft.filter_ms;
  r.features = flow_field_.vectors.size();
  r.vectors = kept_.size();
  derotated_.clear();

  std::optional<double> raw;
  double speed_mps = 0;
  if (r.events == 0) {
    r.skip_reason = SkipReason::no_events;
  } else if (!have_flow) {
    r.skip_reason = processed_any_ ? SkipReason::no_features : SkipReason::first_slice;
  } else if (kept_.empty()) {
    r.skip_reason = SkipReason::no_vectors;
  } else if (!input.rotation.ready()) {
    r.skip_reason = SkipReason::no_imu;
  } else {
    Stopwatch watch;
    derotator_->derotate(flow_field_, kept_, input.rotation.value, derotated_);
    r.mean_flow_px = derotated_.mean_displacement_px();
    r.derotate_ms = watch.restart();
    if (!input.flight_state.ready()) {
      r.skip_reason = SkipReason::no_telemetry;
    } else {
      const TelemetrySample& state = input.flight_state.value;
      const double speed = config_.use_groundspeed && state.groundspeed ? *state.groundspeed : state.airspeed;
      const AltitudeEstimate e = estimator_.estimate(derotated_, {speed, state.roll, state.pitch});
      r.estimate_ms = watch.ms();
      raw = e.altitude_m;
      speed_mps = speed;
      if (raw) r.altitude_raw_sigma_m = e.sigma_m;
      if (!raw) r.skip_reason = SkipReason::unobservable;
    }
  }
  processed_any_ = true;
  r.altitude_raw_m = raw;
  const FilteredAltitude f = filter_.update(r.t_us, raw, r.altitude_raw_sigma_m.value_or(0), speed_mps);
  r.altitude_m = f.altitude_m;
  r.altitude_sigma_m = f.sigma_m;
  r.state = f.state;
  if (f.rejected) r.skip_reason = SkipReason::rejected;

  if (config_.adaptive_slicing && !derotated_.vectors.empty()) out.next_window_us = adaptive_.update(r.mean_flow_px);
  return out;
}

}  // namespace evalt
