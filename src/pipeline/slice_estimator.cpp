#include "evalt/pipeline/slice_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "evalt/core/stopwatch.hpp"
#include "evalt/geometry/frames.hpp"

namespace evalt {

SliceEstimator::SliceEstimator(const PipelineConfig& config, const CameraModel& camera)
    : config_(prepared_for(config, camera)),
      adaptive_(config_.adaptive),
      flow_(config_.flow),
      derotator_(make_derotator(config_.derotation, camera)),
      estimator_(config_.altitude),
      filter_(config_.filter),
      direction_(config_.velocity.direction),
      ground_plane_(config_.velocity.ground_plane),
      calibration_(config_.velocity.calibration),
      gyro_bias_(config_.gyro_bias_estimation),
      R_body_cam_(R_body_cam(config_.altitude.tilt_deg * std::numbers::pi / 180)),
      R_imu_cam_(camera.R_cam_imu.transpose()) {}

VelocitySource SliceEstimator::choose_velocity(std::int64_t t_us, const TelemetrySample& state, FlightState& flight) {
  const VelocitySourceChoice choice = config_.velocity.source;
  const bool any = choice == VelocitySourceChoice::automatic;
  if ((any || choice == VelocitySourceChoice::ground_velocity) && state.has_ground_velocity()) {
    const Eigen::Vector3d v_ned(*state.vn, *state.ve, *state.vd);
    const double norm = v_ned.norm();
    if (norm > 0.1 && v_ned.allFinite()) {
      flight.velocity_body = R_world_body(state.roll, state.pitch, *state.yaw).transpose() * v_ned;
      // A GPS velocity's noise per axis, and the attitude's as a direction error: the
      // receiver's error across the velocity turns it, the attitude's turns it into the body.
      const double s = config_.velocity.ground_velocity_sigma_mps / norm;
      const double attitude = config_.altitude.attitude_sigma_deg * std::numbers::pi / 180;
      flight.velocity_relative_sigma = std::sqrt(s * s + attitude * attitude);
      flight.speed_relative_sigma = s;
      flight.angle_of_attack_sigma_deg = flight.sideslip_sigma_deg =
          flight.velocity_relative_sigma * 180 / std::numbers::pi;
      if (!any || !config_.velocity.fuse_flow_direction) return VelocitySource::ground_velocity;
      // The receiver's error across the velocity and the attitude's turn its direction by
      // about half a degree; a slice's own flow sees the direction in the camera itself, sharply
      // where the flow is long. Each is weighed by its inverse variance (a small-angle mean of
      // the two unit vectors); the speed stays the GPS's.
      const SliceDirection own = slice_direction(state);
      if (!own.usable || own.sigma_deg > config_.velocity.max_direction_sigma_deg) {
        return VelocitySource::ground_velocity;
      }
      const double gps = flight.velocity_relative_sigma;
      const double flow = own.sigma_deg * std::numbers::pi / 180;
      const Eigen::Vector3d d_gps = flight.velocity_body->normalized(), d_flow = R_body_cam_ * own.fit.direction_cam;
      // Two directions further apart than their sigmas allow (a scene that moves, LK misled)
      // are not averaged: the flow's is the one more likely wrong, as the calibration judges it.
      const double apart = std::acos(std::clamp(d_gps.dot(d_flow), -1.0, 1.0));
      if (apart > config_.velocity.calibration.gate_sigma * std::hypot(gps, flow)) {
        return VelocitySource::ground_velocity;
      }
      const double w_gps = 1 / (gps * gps), w_flow = 1 / (flow * flow);
      flight.velocity_body = norm * (w_gps * d_gps + w_flow * d_flow).normalized();
      // As the GPS's alone above, where the flow's weight vanishes.
      flight.velocity_relative_sigma = 1 / std::sqrt(w_gps + w_flow);
      flight.angle_of_attack_sigma_deg = flight.sideslip_sigma_deg =
          flight.velocity_relative_sigma * 180 / std::numbers::pi;
      return VelocitySource::ground_velocity_flow;
    }
  }
  if (any || choice == VelocitySourceChoice::flow_direction) {
    // The slice's own direction is one measurement of the calibration, whose estimate (this
    // slice's included) is then the direction used: one slice's is a few degrees uncertain,
    // the nose's is off by the airframe's unknown angles on every slice alike.
    const SliceDirection own_direction = slice_direction(state);
    const TravelDirection& t = own_direction.fit;
    const double sigma_deg = own_direction.sigma_deg;
    const bool usable = own_direction.usable;
    const bool learnt = usable && sigma_deg <= config_.velocity.max_direction_sigma_deg &&
                        calibration_.update(t_us, R_body_cam_ * t.direction_cam, sigma_deg);
    // Before the calibration has started, a slice sure of its own direction uses it.
    const bool own = !calibration_.learnt() && usable && sigma_deg <= config_.velocity.own_direction_sigma_deg;
    if (calibration_.learnt() || own) {
      const Eigen::Vector3d dir_body =
          own ? Eigen::Vector3d(R_body_cam_ * t.direction_cam) : calibration_.direction_body();
      const TravelDirectionEstimate learnt_direction = calibration_.estimate();
      flight.angle_of_attack_sigma_deg = own ? sigma_deg : learnt_direction.angle_of_attack_sigma_deg;
      flight.sideslip_sigma_deg = own ? sigma_deg : learnt_direction.sideslip_sigma_deg;
      const double dir_sigma_deg = std::max(flight.angle_of_attack_sigma_deg, flight.sideslip_sigma_deg);
      const bool from_this_slice = learnt || own;
      double magnitude = state.airspeed, speed_sigma = config_.altitude.speed_sigma_mps;
      VelocitySource source = from_this_slice ? VelocitySource::flow_airspeed : VelocitySource::calibrated_airspeed;
      if (state.groundspeed) {
        // The ground speed is horizontal: the path's climb or descent adds to it.
        const double horizontal = (R_world_body(state.roll, state.pitch) * dir_body).head<2>().norm();
        if (horizontal > 0.2) {
          magnitude = *state.groundspeed / horizontal;
          speed_sigma = config_.velocity.ground_velocity_sigma_mps;
          source = from_this_slice ? VelocitySource::flow_groundspeed : VelocitySource::calibrated_groundspeed;
        }
      }
      flight.velocity_body = magnitude * dir_body;
      const double s = speed_sigma / std::max(magnitude, 0.1);
      const double d = dir_sigma_deg * std::numbers::pi / 180;
      flight.velocity_relative_sigma = std::sqrt(s * s + d * d);
      flight.speed_relative_sigma = s;
      return source;
    }
  }
  // Along the nose the airframe's angles are as unknown as the calibration's prior says.
  flight.angle_of_attack_sigma_deg = config_.velocity.calibration.angle_of_attack_sigma_deg;
  flight.sideslip_sigma_deg = config_.velocity.calibration.sideslip_sigma_deg;
  return config_.use_groundspeed && state.groundspeed ? VelocitySource::nose_groundspeed
                                                      : VelocitySource::nose_airspeed;
}

SliceEstimator::SliceDirection SliceEstimator::slice_direction(const TelemetrySample& state) {
  SliceDirection d;
  // The fit is not needed where the flow is too short or the bank too steep to judge by it.
  if (derotated_.mean_displacement_px() < config_.velocity.direction_min_flow_px ||
      std::abs(state.roll) > config_.velocity.direction_max_roll_deg * std::numbers::pi / 180) {
    return d;
  }
  d.fit = config_.velocity.direction_fit == DirectionFit::ground_plane
              ? ground_plane_.estimate(derotated_, ground_normal_cam(state.roll, state.pitch, R_body_cam_))
              : direction_.estimate(derotated_);
  d.sigma_deg =
      std::hypot(config_.velocity.direction_sigma_scale * d.fit.sigma_deg, config_.velocity.direction_shared_sigma_deg);
  d.usable = d.fit.valid;
  return d;
}

std::optional<VerticalRate> SliceEstimator::telemetry_rate(const TelemetrySample& state) const {
  if (state.has_ground_velocity()) {
    return VerticalRate{-*state.vd, config_.velocity.ground_velocity_sigma_mps, std::hypot(*state.vn, *state.ve)};
  }
  // An airspeed under 1 m/s (a hover, a log without one) says nothing of where the aircraft goes.
  if (!(state.airspeed >= 1)) return std::nullopt;
  // The velocity the last estimate used, scaled by how the airspeed changed since (a ground
  // velocity keeps its wind), else the airspeed along the nose; turned by the attitude. A
  // direction off by e (the angle of attack's, the pitch's) turns a speed v by v e vertically;
  // the speed's own error scales the vertical part.
  const Eigen::Vector3d velocity = last_velocity_body_
                                       ? Eigen::Vector3d(*last_velocity_body_ * (state.airspeed / last_airspeed_))
                                       : velocity_along_nose(state.airspeed, config_.altitude.angle_of_attack_deg);
  const Eigen::Vector3d level = R_world_body(state.roll, state.pitch) * velocity;
  const double direction_sigma_deg =
      last_velocity_body_ ? last_direction_sigma_deg_ : config_.velocity.calibration.angle_of_attack_sigma_deg;
  const double direction =
      std::hypot(direction_sigma_deg, config_.altitude.attitude_sigma_deg) * std::numbers::pi / 180;
  const double speed = velocity.norm();
  const double relative_speed = config_.altitude.speed_sigma_mps / state.airspeed;
  return VerticalRate{-level.z(), std::max(std::hypot(speed * direction, relative_speed * level.z()), 1e-3),
                      level.head<2>().norm()};
}

SliceOutcome SliceEstimator::process(const cv::Mat& edges, const SliceInput& input, JobRunner* runner,
                                     EventTimeImage* event_times) {
  SliceOutcome out;
  SliceResult& r = out.result;
  r.t_us = input.slice.mid_time();
  r.window_us = input.slice.duration();
  r.events = input.slice.events;
  if (config_.gyro_bias_estimation.enabled) {
    // Every slice with a rotation and a heading extends the span, estimated or not.
    const TelemetrySample& a = input.attitude_at_end.value;
    if (input.rotation.ready() && input.attitude_at_end.ready() && a.yaw) {
      // A held sample (a live run's) is older than the rotation's end: not a span's end.
      gyro_bias_.update(input.rotation.value, R_world_body(a.roll, a.pitch, *a.yaw) * R_body_cam_,
                        a.t == input.slice.mid_time());
    } else {
      gyro_bias_.break_span();
    }
  }

  // Off, the estimator is never fed: it learns nothing and corrects nothing.
  if (gyro_bias_.learnt()) {
    GyroBiasEstimate& g = r.gyro_bias.emplace();
    g.bias_rad_s = config_.gyro_bias + R_imu_cam_ * gyro_bias_.bias_cam();
    g.sigma_rad_s = (R_imu_cam_ * gyro_bias_.covariance() * R_imu_cam_.transpose()).diagonal().cwiseSqrt();
    g.spans = gyro_bias_.spans();
    g.rejected_spans = gyro_bias_.rejected_spans();
  }

  r.corner_budget = flow_.corner_budget();
  r.binning = flow_.binning();
  const bool have_flow = flow_.process(edges, r.t_us, flow_field_, kept_, runner, event_times);
  const SparseFlowTiming& ft = flow_.last_timing();
  r.detect_ms = ft.detect_ms;
  r.pyramid_ms = ft.pyramid_ms;
  r.track_ms = ft.track_ms + ft.filter_ms;
  r.features = flow_field_.vectors.size();
  r.vectors = kept_.size();
  derotated_.clear();

  std::optional<double> raw;
  std::optional<VerticalRate> rate;
  double speed_mps = 0, model_sigma = 0, velocity_sigma = 0;
  const double pixels = std::max(1.0, static_cast<double>(config_.accumulator.resolution.area()));
  // The slicer counts every event of the slice; the tracker sees only those accumulated.
  const double density = static_cast<double>(r.events) / pixels;
  const double image_density = static_cast<double>(input.events_used.value_or(r.events)) / pixels;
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
    derotator_->derotate(flow_field_, kept_, gyro_bias_.corrected(input.rotation.value), derotated_);
    r.mean_flow_px = derotated_.mean_displacement_px();
    r.derotate_ms = watch.restart();
    if (!input.flight_state.ready()) {
      r.skip_reason = SkipReason::no_telemetry;
    } else if (image_density < config_.min_event_density) {
      r.skip_reason = SkipReason::too_few_events;
    } else {
      const TelemetrySample& state = input.flight_state.value;
      r.roll_rad = state.roll;
      r.pitch_rad = state.pitch;
      const double speed = config_.use_groundspeed && state.groundspeed ? *state.groundspeed : state.airspeed;
      FlightState flight{speed, state.roll, state.pitch};
      flight.event_density = image_density;
      r.velocity_source = choose_velocity(r.t_us, state, flight);
      if (gyro_bias_.learnt()) {
        flight.rate_error_covariance = gyro_bias_.rate_error_covariance(input.rotation.value.mean_rate);
      }
      if (calibration_.learnt()) r.travel_direction = calibration_.estimate();
      const AltitudeEstimate e = estimator_.estimate(derotated_, flight);
      r.estimate_ms = watch.ms();
      raw = e.altitude_m;
      // The flow spans the previous slice's mid-time to this one's, so its depth is that of the
      // interval's middle, half a window before t_us: the descent carries it there (on a
      // landing at 3 m, 0.3 % in 10 ms).
      const double ahead_s = 0.5 * flow_field_.interval_s();
      if (raw) raw = *raw - e.down_speed_mps * ahead_s;
      if (raw && !(*raw > 0)) raw.reset();
      speed_mps = flight.velocity_body ? flight.velocity_body->norm() : speed;
      model_sigma = AltitudeFilter::clamped_model_sigma(e.model_error.total());
      velocity_sigma = e.velocity_relative_sigma;
      if (raw) r.altitude_raw_sigma_m = e.sigma_m;
      if (!raw) r.skip_reason = SkipReason::unobservable;
      if (flight.velocity_body && flight.velocity_body->norm() > 0.1 && state.airspeed >= 1) {
        last_velocity_body_ = flight.velocity_body;
        last_airspeed_ = state.airspeed;
        last_direction_sigma_deg_ = flight.angle_of_attack_sigma_deg;
      } else {
        last_velocity_body_.reset();  // on the nose
      }
    }
  }
  processed_any_ = true;
  r.altitude_raw_m = raw;
  // Without an estimate the filter predicts; the telemetry says how the aircraft climbs.
  if (!raw && input.flight_state.ready()) rate = telemetry_rate(input.flight_state.value);
  const FilteredAltitude f =
      filter_.update(r.t_us, raw, r.altitude_raw_sigma_m.value_or(0), speed_mps, model_sigma, rate);
  // What the raw estimate errs by: its features' spread and floor, as far as the filter found
  // the slices scattering wider, and what its neighbours share (the velocity's error among it,
  // which the weighing sigma holds too, so it is taken out of that part).
  if (raw) {
    const double weighing = *r.altitude_raw_sigma_m / *raw;
    const double own =
        f.sigma_inflation * std::sqrt(std::max(weighing * weighing - velocity_sigma * velocity_sigma, 0.0));
    r.altitude_raw_sigma_m = *raw * std::hypot(own, model_sigma);
  }
  r.altitude_m = f.altitude_m;
  r.altitude_sigma_m = f.sigma_m;
  r.state = f.state;
  r.sigma_inflation = f.sigma_inflation;
  if (f.rejected) r.skip_reason = SkipReason::rejected;

  if (config_.adaptive_slicing) {
    if (!derotated_.vectors.empty() || adaptive_.sparse(density)) {
      out.next_window_us = adaptive_.update(r.mean_flow_px, density);
    }
  }
  return out;
}

}  // namespace evalt
