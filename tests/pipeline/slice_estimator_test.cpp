#include "evalt/pipeline/slice_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>
#include <vector>

#include "support/synthetic_edges.hpp"

namespace evalt {
namespace {

/// A camera looking straight down (tilt 90 degrees) from `altitude`, flying forward: body x
/// is the image's -y, so the ground moves down the image, uniformly (a pinhole translating
/// parallel to a plane sees the same flow everywhere), by f v dt / h pixels per slice pair.
constexpr double f_px = 400, airspeed = 15, slice_s = 0.02;
/// A slice's nominal event count: 0.05 per pixel, above `min_event_density` (the images are drawn).
constexpr std::size_t dense_events = 15'360;

CameraModel nadir_camera() {
  CameraModel c;
  c.resolution = {640, 480};
  c.fx = c.fy = f_px;
  c.cx = 319.5;
  c.cy = 239.5;
  c.tilt_deg = 90;
  return c;
}

const test::EdgeScene& scene() {
  static const test::EdgeScene s = test::random_edge_scene({640, 480}, 0.12, 5);
  return s;
}

cv::Mat ground_at(double shift_px) { return test::render(scene(), {640, 480}, test::make_warp({0, shift_px})); }

SliceInput input(int index, std::size_t events, bool imu = true, bool telemetry = true) {
  SliceInput in;
  const auto t0 = static_cast<std::int64_t>(index * slice_s * 1e6);
  in.slice = {t0, t0 + static_cast<std::int64_t>(slice_s * 1e6), index, events};
  if (imu) {
    in.rotation.status = SensorStatus::ready;
    in.rotation.value.interval_s = slice_s;  // no rotation
  }
  if (telemetry) {
    in.flight_state.status = SensorStatus::ready;
    in.flight_state.value = {in.slice.mid_time(), airspeed, 0, 0};
  }
  return in;
}

PipelineConfig fixed_windows() {
  PipelineConfig c;
  c.adaptive_slicing = false;
  c.slicer.window_us = static_cast<std::int64_t>(slice_s * 1e6);
  return c;
}

TEST(SliceEstimator, AltitudeFromAKnownShiftOfTheGround) {
  for (const double h : {10.0, 20.0, 40.0}) {
    SliceEstimator estimator(fixed_windows(), nadir_camera());
    const double shift = f_px * airspeed * slice_s / h;  // 30, 15, 7.5 px
    EXPECT_EQ(estimator.process(ground_at(0), input(0, dense_events)).result.skip_reason, SkipReason::first_slice);
    const SliceOutcome o = estimator.process(ground_at(shift), input(1, dense_events));
    ASSERT_TRUE(o.result.altitude_raw_m.has_value()) << h << " m: " << to_string(o.result.skip_reason);
    EXPECT_NEAR(*o.result.altitude_raw_m, h, 0.02 * h) << shift << " px";
    // The robust filter waits for a second estimate that agrees with the first.
    EXPECT_FALSE(o.result.altitude_m.has_value());
    EXPECT_NEAR(o.result.mean_flow_px, shift, 0.02 * shift);
    EXPECT_GE(o.result.vectors, 100u);
    EXPECT_FALSE(o.next_window_us.has_value());  // adaptive slicing off
    const SliceOutcome second = estimator.process(ground_at(2 * shift), input(2, dense_events));
    ASSERT_TRUE(second.result.altitude_m.has_value());
    EXPECT_NEAR(*second.result.altitude_m, h, 0.02 * h);
    EXPECT_EQ(second.result.state, AltitudeState::fresh);
  }
}

TEST(SliceEstimator, EachMissingInputHasItsReasonAndNoStaleEstimate) {
  SliceEstimator estimator(fixed_windows(), nadir_camera());
  const double shift = 6;
  const auto expect = [&](const SliceOutcome& o, SkipReason reason, bool altitude, bool held) {
    EXPECT_EQ(o.result.skip_reason, reason) << to_string(o.result.skip_reason);
    EXPECT_EQ(o.result.altitude_raw_m.has_value(), reason == SkipReason::none);
    EXPECT_EQ(o.result.altitude_m.has_value(), altitude);
    EXPECT_EQ(o.result.held(), held);
  };
  expect(estimator.process(ground_at(0), input(0, dense_events)), SkipReason::first_slice, false, false);
  expect(estimator.process(cv::Mat::zeros(480, 640, CV_8UC1), input(1, 0)), SkipReason::no_events, false, false);
  // The blank slice had no corners: nothing to track into the next one.
  expect(estimator.process(ground_at(2 * shift), input(2, dense_events)), SkipReason::no_features, false, false);
  expect(estimator.process(ground_at(3 * shift), input(3, dense_events, false)), SkipReason::no_imu, false, false);
  expect(estimator.process(ground_at(4 * shift), input(4, dense_events, true, false)), SkipReason::no_telemetry, false,
         false);
  const SliceOutcome first = estimator.process(ground_at(5 * shift), input(5, dense_events));
  expect(first, SkipReason::none, false, false);  // one estimate does not start the robust filter
  EXPECT_NEAR(*first.result.altitude_raw_m, f_px * airspeed * slice_s / shift, 0.5);
  expect(estimator.process(ground_at(6 * shift), input(6, dense_events)), SkipReason::none, true, false);
  // Now the filter has a state: without a raw estimate it predicts, and says it held.
  expect(estimator.process(ground_at(7 * shift), input(7, dense_events, true, false)), SkipReason::no_telemetry, true,
         true);
  // A track lost entirely: a blank edge image with events (the filter still holds).
  expect(estimator.process(cv::Mat::zeros(480, 640, CV_8UC1), input(8, dense_events)), SkipReason::no_vectors, true,
         true);
}

TEST(SliceEstimator, TheWindowDecisionFollowsTheDerotatedFlow) {
  PipelineConfig c;                  // adaptive: starts at the controller's 20 ms
  c.adaptive.threshold = 0;          // decide on every slice
  c.adaptive.min_event_density = 0;  // the slices' event counts are nominal here
  for (const auto& [shift, window] : std::vector<std::pair<double, std::int64_t>>{{4, 21'000}, {12, 19'000}}) {
    SliceEstimator estimator(c, nadir_camera());
    EXPECT_FALSE(estimator.process(ground_at(0), input(0, dense_events)).next_window_us.has_value());  // no flow yet
    const SliceOutcome o = estimator.process(ground_at(shift), input(1, dense_events));
    ASSERT_TRUE(o.next_window_us.has_value());
    EXPECT_EQ(*o.next_window_us, window) << shift << " px against the 7 px setpoint";
  }
}

TEST(SliceEstimator, TooFewEventsGiveNoEstimateButTheirFlowStillSteersTheWindow) {
  PipelineConfig c;
  c.adaptive.threshold = 0;
  c.adaptive.min_event_density = 0;
  SliceEstimator estimator(c, nadir_camera());
  estimator.process(ground_at(0), input(0, dense_events));
  // 3000 events on 640x480 pixels: 0.0098 per pixel, under the 0.01 asked for.
  const SliceOutcome sparse = estimator.process(ground_at(4), input(1, 3000));
  EXPECT_EQ(sparse.result.skip_reason, SkipReason::too_few_events);
  EXPECT_FALSE(sparse.result.altitude_raw_m.has_value());
  EXPECT_NEAR(sparse.result.mean_flow_px, 4, 0.1);
  ASSERT_TRUE(sparse.next_window_us.has_value());
  EXPECT_EQ(*sparse.next_window_us, 21'000);  // 4 px against the 7 px setpoint
  // 3100 (0.0101 per pixel) are enough.
  const SliceOutcome enough = estimator.process(ground_at(8), input(2, 3100));
  EXPECT_EQ(enough.result.skip_reason, SkipReason::none);
  EXPECT_TRUE(enough.result.altitude_raw_m.has_value());
  // 0 asks for none.
  c.min_event_density = 0;
  SliceEstimator any(c, nadir_camera());
  any.process(ground_at(0), input(0, 1));
  EXPECT_TRUE(any.process(ground_at(4), input(1, 1)).result.altitude_raw_m.has_value());
}

/// Level at 20 m for 10 slices, then 10 slices with too few events while the telemetry says
/// the aircraft descends at about 1 m/s: by the GPS's vertical velocity, or, without a GPS
/// velocity, by a nose 4 degrees down on the airspeed (15 sin 4 deg = 1.05 m/s). Returns the
/// last level output, then the held ones.
std::vector<double> held_descent(bool use_vertical_rate, bool gps) {
  PipelineConfig c = fixed_windows();
  c.filter.use_vertical_rate = use_vertical_rate;
  SliceEstimator estimator(c, nadir_camera());
  const double shift = f_px * airspeed * slice_s / 20;
  const auto telemetry = [&](SliceInput in, bool descending) {
    if (gps) {
      in.flight_state.value.yaw = 0;
      in.flight_state.value.vn = airspeed;
      in.flight_state.value.ve = 0;
      in.flight_state.value.vd = descending ? 1.0 : 0.0;
    } else {
      in.flight_state.value.pitch = descending ? -4 * std::numbers::pi / 180 : 0;
    }
    return in;
  };
  std::vector<double> out;
  std::optional<double> level;
  for (int i = 0; i <= 10; ++i) {
    level = estimator.process(ground_at(i * shift), telemetry(input(i, dense_events), false)).result.altitude_m;
  }
  out.push_back(level.value_or(0));
  for (int i = 11; i <= 20; ++i) {
    const SliceOutcome o = estimator.process(ground_at(i * shift), telemetry(input(i, 3000), true));
    EXPECT_EQ(o.result.skip_reason, SkipReason::too_few_events);
    EXPECT_TRUE(o.result.held());
    out.push_back(o.result.altitude_m.value_or(0));
  }
  return out;
}

TEST(SliceEstimator, ASliceWithTooFewEventsHoldsAlongTheTelemetrysVerticalRate) {
  for (const bool gps : {true, false}) {
    const char* what = gps ? "GPS" : "air data";
    const std::vector<double> with_rate = held_descent(true, gps), without = held_descent(false, gps);
    ASSERT_EQ(with_rate.size(), 11u);
    EXPECT_NEAR(with_rate[0], 20, 0.05) << what;
    // Held at the telemetry's rate. Ten level estimates left the filter's own rate uncertain,
    // and a rate also says where the altitude was: the first held slice drops 0.1 m more.
    const double rate = (with_rate[2] - with_rate[10]) / (8 * slice_s);
    EXPECT_NEAR(rate, gps ? 1.0 : 1.05, 0.1) << what;
    EXPECT_LT(with_rate[0] - with_rate[10], 0.35) << what;
    // Without it, the level flight's rate.
    EXPECT_NEAR(without[10], without[0], 0.01) << what;
  }
}

TEST(SliceEstimator, ASparseSliceLengthensTheWindowWithoutAnyFlow) {
  // 3000 events on 640x480 pixels, under 0.02 per pixel: longer by 1.25, no flow needed.
  SliceEstimator estimator(PipelineConfig{}, nadir_camera());
  const SliceOutcome o = estimator.process(ground_at(0), input(0, 3000));
  ASSERT_TRUE(o.next_window_us.has_value());
  EXPECT_EQ(*o.next_window_us, 25'000);
  // 10000 (0.033 per pixel) and no flow yet: no decision.
  SliceEstimator dense(PipelineConfig{}, nadir_camera());
  EXPECT_FALSE(dense.process(ground_at(0), input(0, 10'000)).next_window_us.has_value());
}

/// Straight down at 20 m/s while flying 15 m/s forward: the ground seen from h(t) = 10.4 m -
/// 20 m/s t, each slice's image taken at its mid-time (10, 30 and 50 ms).
constexpr double descent_mps = 20;
double descent_altitude(double t_s) { return 10.4 - descent_mps * t_s; }
cv::Mat descent_image(int k) {
  const double t = (k + 0.5) * slice_s, h = descent_altitude(t);
  return test::render(scene(), {640, 480}, test::make_warp({0, f_px * airspeed * t / h}, 0, 10.0 / h, {319.5, 239.5}));
}
/// The descent's slice `k`, its telemetry's ground velocity turned `turn_rad` in the vertical
/// plane (its length kept).
SliceInput descending(int k, double turn_rad = 0) {
  SliceInput in = input(k, dense_events);
  in.flight_state.value.yaw = 0;
  in.flight_state.value.vn = airspeed * std::cos(turn_rad) - descent_mps * std::sin(turn_rad);
  in.flight_state.value.ve = 0;
  in.flight_state.value.vd = airspeed * std::sin(turn_rad) + descent_mps * std::cos(turn_rad);
  return in;
}

TEST(SliceEstimator, TheAltitudeIsThatOfTheSlicesMidTimeOnADescent) {
  // The flow between two images is that of the middle of their interval, where the altitude is
  // 0.2 m higher than at the later slice's mid-time, which the estimate must give.
  SliceEstimator estimator(fixed_windows(), nadir_camera());
  EXPECT_EQ(estimator.process(descent_image(0), descending(0)).result.skip_reason, SkipReason::first_slice);
  for (int k = 1; k <= 2; ++k) {
    const SliceOutcome o = estimator.process(descent_image(k), descending(k));
    ASSERT_TRUE(o.result.altitude_raw_m.has_value()) << to_string(o.result.skip_reason);
    // The flow's direction, exact here too, is fused with the ground velocity's.
    EXPECT_EQ(o.result.velocity_source, VelocitySource::ground_velocity_flow);
    const double at_mid = descent_altitude((k + 0.5) * slice_s);  // 9.8 m, then 9.4 m
    EXPECT_NEAR(*o.result.altitude_raw_m, at_mid, 0.004 * at_mid)
        << "slice " << k << ", at the interval's middle " << descent_altitude(k * slice_s);
  }
}

/// The raw altitude's relative error on the descent's second slice, and its velocity source,
/// with the ground velocity turned `turn_deg`.
std::pair<double, VelocitySource> descent_error(const PipelineConfig& config, double turn_deg) {
  const double turn = turn_deg * std::numbers::pi / 180;
  SliceEstimator estimator(config, nadir_camera());
  estimator.process(descent_image(0), descending(0, turn));
  const SliceOutcome o = estimator.process(descent_image(1), descending(1, turn));
  if (!o.result.altitude_raw_m) return {1, o.result.velocity_source};
  return {std::abs(*o.result.altitude_raw_m / descent_altitude(1.5 * slice_s) - 1), o.result.velocity_source};
}

TEST(SliceEstimator, TheFlowsDirectionPullsAWrongGroundVelocityTowardsTheTruth) {
  // The descent, its ground velocity turned 1 degree: along it every feature's depth errs by
  // about a percent. The flow's own direction is exact here and claims about 0.3 degrees, as
  // the GPS's does (0.1 m/s at 25 m/s and the attitude's 0.2 degrees), so the fused direction
  // comes about halfway back: neither is ignored.
  PipelineConfig gps_only = fixed_windows();
  gps_only.velocity.fuse_flow_direction = false;
  const auto [gps_error, gps_source] = descent_error(gps_only, 1);
  const auto [fused_error, fused_source] = descent_error(fixed_windows(), 1);
  EXPECT_EQ(gps_source, VelocitySource::ground_velocity);
  EXPECT_EQ(fused_source, VelocitySource::ground_velocity_flow);
  EXPECT_GT(gps_error, 0.008);
  EXPECT_LT(fused_error, 0.7 * gps_error);
  EXPECT_GT(fused_error, 0.3 * gps_error);
  // A GPS that claims 2 degrees for its attitude weighs about 40 times less than the flow: the
  // fused direction is nearly the flow's, also for a GPS 2 degrees off.
  PipelineConfig unsure_gps = fixed_windows();
  unsure_gps.altitude.attitude_sigma_deg = 2;
  const double unsure_gps_error = descent_error(gps_only, 2).first;
  const auto [unsure_fused_error, unsure_source] = descent_error(unsure_gps, 2);
  EXPECT_EQ(unsure_source, VelocitySource::ground_velocity_flow);
  EXPECT_GT(unsure_gps_error, 0.015);
  EXPECT_LT(unsure_fused_error, 0.2 * unsure_gps_error);
  // 4 degrees apart, beyond 3 sigmas of their difference: one of them is wrong, and the flow's
  // is not trusted over the GPS's.
  EXPECT_EQ(descent_error(fixed_windows(), 4).second, VelocitySource::ground_velocity);
  std::printf("1 degree off: along the GPS %.2f %%, fused %.2f %%; 2 degrees off, the GPS unsure: %.2f %%, %.2f %%\n",
              100 * gps_error, 100 * fused_error, 100 * unsure_gps_error, 100 * unsure_fused_error);
}

/// The descent's slice `k` with the airspeed alone in the telemetry (no GPS), in still air.
SliceInput descending_on_airspeed(int k) {
  SliceInput in = input(k, dense_events);
  in.flight_state.value.airspeed = std::hypot(airspeed, descent_mps);  // 25 m/s
  return in;
}

TEST(SliceEstimator, BeforeTheCalibrationStartsASliceSureOfItsDirectionUsesIt) {
  // The descent flown on the airspeed: the air meets the body 53 degrees below its nose, far
  // outside the calibration's prior (3 degrees of angle of attack), so it does not start (nor
  // could it in two slices: it takes ten). Along
  // the nose the ground below moves 25 m/s, not 15, and the altitude reads 5/3 of the truth.
  // The slice's own direction is exact and claims far less than the nose's 3 degrees.
  PipelineConfig nose_config = fixed_windows();
  nose_config.velocity.own_direction_sigma_deg = 0;
  SliceEstimator own(fixed_windows(), nadir_camera()), nose(nose_config, nadir_camera());
  own.process(descent_image(0), descending_on_airspeed(0));
  nose.process(descent_image(0), descending_on_airspeed(0));
  for (int k = 1; k <= 2; ++k) {
    const double at_mid = descent_altitude((k + 0.5) * slice_s);
    const SliceOutcome o = own.process(descent_image(k), descending_on_airspeed(k));
    ASSERT_TRUE(o.result.altitude_raw_m.has_value()) << to_string(o.result.skip_reason);
    EXPECT_EQ(o.result.velocity_source, VelocitySource::flow_airspeed);
    EXPECT_NEAR(*o.result.altitude_raw_m, at_mid, 0.01 * at_mid) << "slice " << k;
    const SliceOutcome n = nose.process(descent_image(k), descending_on_airspeed(k));
    ASSERT_TRUE(n.result.altitude_raw_m.has_value()) << to_string(n.result.skip_reason);
    EXPECT_EQ(n.result.velocity_source, VelocitySource::nose_airspeed);
    EXPECT_GT(*n.result.altitude_raw_m, 1.3 * at_mid) << "slice " << k;
  }
}

}  // namespace
}  // namespace evalt
