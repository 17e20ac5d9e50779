#include "evalt/altitude/altitude_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <numeric>
#include <string>

#include "evalt/altitude/focus_of_expansion.hpp"
#include "evalt/core/error.hpp"
#include "evalt/geometry/frames.hpp"
#include "support/exact_camera.hpp"

namespace evalt {
namespace {

constexpr double deg = std::numbers::pi / 180;

struct Result {
  std::optional<double> altitude;
  int features;
  double sigma_m;
};

/// The interval that keeps the largest displacement near 10 px, as the adaptive slicer would.
std::int64_t interval_for(const test::ExactFlight& f) {
  const double px_per_s = f.fx * (f.airspeed / f.altitude_m + f.w_cam.norm());
  return std::clamp<std::int64_t>(static_cast<std::int64_t>(10.0 / px_per_s * 1e6), 2'000, 25'000);
}

/// The flight's exact flow over `interval_for` it, derotated by its own gyro.
DerotatedFlow derotated_of(test::ExactFlight& f, double noise_px = 0, unsigned seed = 1) {
  f.t_to = f.t_from + interval_for(f);
  return test::derotated_exact_flow(f, noise_px, seed);
}

Result estimate(test::ExactFlight f, AltitudeAggregation mode, double noise_px = 0, unsigned seed = 1,
                AltitudeEstimatorConfig config = {}) {
  const DerotatedFlow derotated = derotated_of(f, noise_px, seed);
  const CameraModel cam = test::camera_of(f);
  config.aggregation = mode;
  config.tilt_deg = cam.tilt_deg;
  AltitudeEstimator estimator(config);
  const auto e = estimator.estimate(derotated, {f.airspeed, f.roll, f.pitch});
  return {e.altitude_m, e.features_used, e.sigma_m};
}

TEST(AltitudeEstimator, AKnownVelocityWithAngleOfAttackAndCrabGivesTheExactAltitude) {
  // 15 m/s through the air at 4 degrees of angle of attack, crabbed 13 degrees by a crosswind:
  // the camera's velocity is not along the nose. Given it, every feature is exact; the
  // thesis' model (airspeed along the nose) is several percent off; the direction of travel
  // from the flow itself with the true speed is exact again.
  test::ExactFlight f;
  f.altitude_m = 25;
  f.roll = 0.1;
  f.pitch = 0.05;
  const double a = 4 * deg, crab = 13 * deg;
  const Eigen::Vector3d v_body = 15 * Eigen::Vector3d(std::cos(a) * std::cos(crab), std::sin(crab), std::sin(a));
  f.velocity_body = v_body;
  const DerotatedFlow derotated = derotated_of(f);
  const CameraModel cam = test::camera_of(f);
  AltitudeEstimator estimator({.tilt_deg = cam.tilt_deg});
  const AltitudeEstimate known = estimator.estimate(derotated, {15, f.roll, f.pitch, v_body, 0.01});
  ASSERT_TRUE(known.altitude_m);
  EXPECT_NEAR(*known.altitude_m, 25, 25 * 1e-4);
  EXPECT_NEAR(known.velocity_relative_sigma, 0.01, 1e-12);
  const AltitudeEstimate nose = estimator.estimate(derotated, {15, f.roll, f.pitch});
  ASSERT_TRUE(nose.altitude_m);
  EXPECT_GT(std::abs(*nose.altitude_m / 25 - 1), 0.03);
  const TravelDirection travel = FocusOfExpansion().estimate(derotated);
  ASSERT_TRUE(travel.valid);
  const Eigen::Vector3d v_cam = R_body_cam(cam.tilt_deg * deg).transpose() * v_body;
  EXPECT_LT(std::acos(std::min(1.0, travel.direction_cam.dot(v_cam.normalized()))) / deg, 0.05);
  const Eigen::Vector3d from_flow = R_body_cam(cam.tilt_deg * deg) * (15 * travel.direction_cam);
  const AltitudeEstimate seen = estimator.estimate(derotated, {15, f.roll, f.pitch, from_flow, 0.01});
  ASSERT_TRUE(seen.altitude_m);
  EXPECT_NEAR(*seen.altitude_m, 25, 25 * 2e-3);
}

TEST(AltitudeEstimator, ItsSigmaIsTheSpeedsAndTheFloorOnExactFlow) {
  test::ExactFlight f;
  f.altitude_m = 20;
  f.airspeed = 15;
  const Result r = estimate(f, AltitudeAggregation::median);
  ASSERT_TRUE(r.altitude);
  // No spread in the evidence: the speed's 0.5 m/s of 15 and the 1.5 % floor.
  EXPECT_NEAR(r.sigma_m, *r.altitude * std::hypot(0.5 / 15, 0.015), 0.002 * *r.altitude);
}

// Each term of the model-error budget is the estimate's change when its parameter moves by its
// sigma. Told each parameter wrong by exactly that sigma, the error the exact flow shows must
// match the term (one of the two moves is the truth; the exact flow's own discretisation
// differs from the model by a few parts in ten thousand), and not lie far below it.
TEST(AltitudeEstimator, EachModelErrorTermCoversItsParameterWrongByItsSigma) {
  const auto relative_error = [](const AltitudeEstimate& e, double truth) {
    return std::abs(std::log(*e.altitude_m / truth));
  };
  test::ExactFlight f;
  f.altitude_m = 20;
  f.pitch = 0.03;
  const double a = 3 * deg;
  f.velocity_body = 15 * Eigen::Vector3d(std::cos(a), 0, std::sin(a));
  const DerotatedFlow derotated = derotated_of(f);
  const double tilt = f.tilt_rad / deg;
  AltitudeEstimator estimator({.tilt_deg = tilt,
                               .gyro_bias_sigma_deg_s = 0,
                               .focal_length_sigma = 0,
                               .tilt_sigma_deg = 0,
                               .short_flow_sigma = 0});
  // The airspeed along the nose, the true angle of attack 3 degrees, its sigma 3.
  FlightState nose{15, f.roll, f.pitch};
  nose.speed_relative_sigma = 0;
  nose.angle_of_attack_sigma_deg = 3;
  const AltitudeEstimate e = estimator.estimate(derotated, nose);
  ASSERT_TRUE(e.altitude_m);
  const double velocity_error = relative_error(e, 20);
  EXPECT_GT(velocity_error, 0.03);  // the bias is real: a few percent
  EXPECT_GE(e.model_error.velocity, 0.99 * velocity_error);
  EXPECT_LT(e.model_error.velocity, 1.3 * velocity_error);
  EXPECT_EQ(e.model_error.camera, 0);
  EXPECT_EQ(e.model_error.flow_scale, 0);  // about 10 px of flow
  // Five times as long an interval: five times the flow, and LK's scale error counts beyond 10 px.
  test::ExactFlight longer_interval = f;
  longer_interval.t_to = longer_interval.t_from + 5 * interval_for(f);
  const AltitudeEstimate large = estimator.estimate(test::derotated_exact_flow(longer_interval), nose);
  ASSERT_TRUE(large.altitude_m);
  EXPECT_GT(large.mean_flow_px, 15);
  EXPECT_NEAR(large.model_error.flow_scale, 0.003 * (large.mean_flow_px - 10), 1e-12);
  // A sparse slice (0.01 events per pixel against 0.04): 0.05 times (0.04 / 0.01 - 1) more, in
  // quadrature; none at or above 0.04, nor when the density is not known.
  FlightState sparse = nose;
  sparse.event_density = 0.01;
  const double beyond = 0.003 * (large.mean_flow_px - 10);
  EXPECT_NEAR(estimator.estimate(test::derotated_exact_flow(longer_interval), sparse).model_error.flow_scale,
              std::hypot(beyond, 0.15), 1e-12);
  sparse.event_density = 0.02;
  EXPECT_NEAR(estimator.estimate(derotated, sparse).model_error.flow_scale, 0.05, 1e-12);
  // The estimate itself is the same: the term changes what is claimed.
  EXPECT_EQ(*estimator.estimate(derotated, sparse).altitude_m, *e.altitude_m);
  sparse.event_density = 0.04;
  EXPECT_EQ(estimator.estimate(derotated, sparse).model_error.flow_scale, 0);
  sparse.event_density = -1;  // not known
  EXPECT_EQ(estimator.estimate(derotated, sparse).model_error.flow_scale, 0);
  // A fifth of the interval: a fifth of the flow, under 2 px. 0.1 times (2 px / flow - 1).
  test::ExactFlight shorter_interval = f;
  shorter_interval.t_to = shorter_interval.t_from + interval_for(f) / 5;
  const DerotatedFlow short_flow = test::derotated_exact_flow(shorter_interval);
  const AltitudeEstimate short_estimate =
      AltitudeEstimator({.tilt_deg = tilt, .gyro_bias_sigma_deg_s = 0, .focal_length_sigma = 0, .tilt_sigma_deg = 0})
          .estimate(short_flow, nose);
  ASSERT_TRUE(short_estimate.altitude_m);
  ASSERT_LT(short_estimate.mean_flow_px, 2.5);
  EXPECT_NEAR(short_estimate.model_error.flow_scale, 0.1 * std::max(0.0, 2 / short_estimate.mean_flow_px - 1), 1e-12);
  EXPECT_EQ(estimator.estimate(short_flow, nose).model_error.flow_scale, 0);

  // The true velocity, the pitch told 0.2 degrees high: the attitude's term covers it.
  FlightState known{15, f.roll, f.pitch + 0.2 * deg, f.velocity_body, 0};
  known.speed_relative_sigma = 0;
  const AltitudeEstimate pitched = AltitudeEstimator({.tilt_deg = tilt,
                                                      .attitude_sigma_deg = 0.2,
                                                      .gyro_bias_sigma_deg_s = 0,
                                                      .focal_length_sigma = 0,
                                                      .tilt_sigma_deg = 0})
                                       .estimate(derotated, known);
  ASSERT_TRUE(pitched.altitude_m);
  EXPECT_LT(pitched.model_error.velocity, 1e-12);
  EXPECT_GE(pitched.model_error.attitude, 0.99 * relative_error(pitched, 20));
  EXPECT_LT(pitched.model_error.attitude, 1.5 * relative_error(pitched, 20) + 1e-3);

  // The tilt told 0.5 degrees high: h = V sin^2(depression) / flow in level flight, so 2 cot 45
  // degrees = 2 per radian, 1.75 % per half degree.
  f.pitch = 0;
  const DerotatedFlow level = derotated_of(f);
  known.pitch = 0;
  const AltitudeEstimate tilted = AltitudeEstimator({.tilt_deg = tilt + 0.5,
                                                     .attitude_sigma_deg = 0,
                                                     .gyro_bias_sigma_deg_s = 0,
                                                     .focal_length_sigma = 0,
                                                     .tilt_sigma_deg = 0.5})
                                      .estimate(level, known);
  ASSERT_TRUE(tilted.altitude_m);
  EXPECT_GE(tilted.model_error.camera, 0.99 * relative_error(tilted, 20));
  EXPECT_LT(tilted.model_error.camera, 1.3 * relative_error(tilted, 20));
  EXPECT_NEAR(tilted.model_error.camera, 2 * 0.5 * deg, 0.003);
  // The true focal length 1 % longer than the calibration's: every flow reads 1 % long in
  // angle, and the term of a 1 % sigma covers it.
  test::ExactFlight longer = f;
  longer.fx *= 1.01;
  longer.fy *= 1.01;
  const CameraModel calibrated = test::camera_of(f);
  longer.t_to = longer.t_from + interval_for(f);
  const DerotatedFlow seen = test::derotated_exact_flow(longer, 0, 1, &calibrated);
  const AltitudeEstimate focal = AltitudeEstimator({.tilt_deg = tilt,
                                                    .attitude_sigma_deg = 0,
                                                    .gyro_bias_sigma_deg_s = 0,
                                                    .focal_length_sigma = 0.01,
                                                    .tilt_sigma_deg = 0})
                                     .estimate(seen, known);
  ASSERT_TRUE(focal.altitude_m);
  EXPECT_GT(relative_error(focal, 20), 0.007);  // most of the 1 %, as the weighed median sees it
  EXPECT_GE(focal.model_error.camera, 0.99 * relative_error(focal, 20));
  EXPECT_LT(focal.model_error.camera, 1.3 * relative_error(focal, 20));
  EXPECT_NEAR(focal.model_error.total(), 0.01, 1e-12);

  // The gyro 0.5 degrees per second off about each of the camera's axes in turn: the
  // derotation leaves the bias in every vector, and the rotation's term covers each.
  for (int axis = 0; axis < 3; ++axis) {
    test::ExactFlight biased = f;
    biased.t_to = biased.t_from + interval_for(f);
    const Eigen::Vector3d bias_imu = f.R_cam_imu.transpose() * (0.5 * deg * Eigen::Vector3d::Unit(axis));
    const DerotatedFlow drifting = test::derotated_exact_flow(biased, 0, 1, nullptr, bias_imu);
    const AltitudeEstimate rotated = AltitudeEstimator({.tilt_deg = tilt,
                                                        .attitude_sigma_deg = 0,
                                                        .gyro_bias_sigma_deg_s = 0.5,
                                                        .focal_length_sigma = 0,
                                                        .tilt_sigma_deg = 0})
                                         .estimate(drifting, known);
    ASSERT_TRUE(rotated.altitude_m);
    const double error = relative_error(rotated, 20);
    EXPECT_GE(rotated.model_error.rotation, 0.99 * error) << axis;
    // About the x axis, which pitches the view, the bias moves the estimate most: about 2 %.
    if (axis == 0) {
      EXPECT_GT(error, 0.015);
      EXPECT_LT(rotated.model_error.rotation, 1.3 * error);
    }
    EXPECT_EQ(rotated.model_error.total(), rotated.model_error.rotation) << axis;
  }
}

// The learnt gyro bias' covariance, camera frame, replaces the config's sigma per axis: a bias
// along the covariance's one uncertain direction is covered by it, and a covariance of zero
// counts nothing whatever the config says.
TEST(AltitudeEstimator, TheLearntRateCovarianceReplacesTheConfigsGyroSigma) {
  test::ExactFlight f;
  f.altitude_m = 20;
  f.pitch = 0;
  const double tilt = f.tilt_rad / deg;
  f.t_to = f.t_from + interval_for(f);
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 1, 0).normalized();  // between pitch and yaw of the view
  const double sigma = 0.5 * deg;
  const DerotatedFlow drifting = test::derotated_exact_flow(f, 0, 1, nullptr, f.R_cam_imu.transpose() * (sigma * axis));
  AltitudeEstimator estimator({.tilt_deg = tilt,
                               .attitude_sigma_deg = 0,
                               .gyro_bias_sigma_deg_s = 0.1,
                               .focal_length_sigma = 0,
                               .tilt_sigma_deg = 0});
  FlightState learnt{15, f.roll, f.pitch, f.velocity_body, 0};
  learnt.speed_relative_sigma = 0;
  learnt.rate_error_covariance = sigma * sigma * axis * axis.transpose();
  const AltitudeEstimate e = estimator.estimate(drifting, learnt);
  ASSERT_TRUE(e.altitude_m);
  const double error = std::abs(std::log(*e.altitude_m / 20));
  EXPECT_GT(error, 0.01);  // mostly the x axis' share: about 1.4 %
  EXPECT_GE(e.model_error.rotation, 0.99 * error);
  EXPECT_LT(e.model_error.rotation, 1.3 * error);
  // The config's 0.1 per axis alone would claim less than the error.
  learnt.rate_error_covariance.reset();
  EXPECT_LT(estimator.estimate(drifting, learnt).model_error.rotation, 0.5 * error);
  learnt.rate_error_covariance = Eigen::Matrix3d::Zero();
  EXPECT_EQ(estimator.estimate(drifting, learnt).model_error.rotation, 0);
}

TEST(AltitudeEstimator, ItsSigmaFromTheEvidenceCoversTheErrorAsOftenAsItClaims) {
  // Pixel noise only, the speed's and the floor's parts off: the median's standard error
  // from the spread of the h_i must cover the error within 2 sigma about 95 % of the time.
  int within = 0, n = 0;
  for (unsigned seed = 1; seed <= 200; ++seed) {
    test::ExactFlight f;
    f.altitude_m = 10 + seed % 20;
    f.airspeed = 15;
    const Result r =
        estimate(f, AltitudeAggregation::median, 0.5, seed, {.speed_sigma_mps = 0, .min_relative_sigma = 0});
    if (!r.altitude) continue;
    ++n;
    within += std::abs(*r.altitude - f.altitude_m) <= 2 * r.sigma_m ? 1 : 0;
  }
  ASSERT_GT(n, 190);
  const double coverage = static_cast<double>(within) / n;
  RecordProperty("coverage", std::to_string(coverage));
  EXPECT_GT(coverage, 0.85);
  EXPECT_LT(coverage, 0.995);
}

TEST(AltitudeEstimator, EveryModeRecoversTheAltitudeFromExactFlow) {
  int cases = 0;
  for (const bool distorted : {false, true}) {
    for (const double h : {2.0, 5.0, 20.0, 50.0}) {
      for (const double speed : {10.0, 25.0}) {
        for (const double roll : {-40.0, 0.0, 25.0, 40.0}) {
          for (const double pitch : {-8.0, 6.0}) {
            for (const double rate : {0.0, 200.0}) {
              test::ExactFlight f;
              f.altitude_m = h;
              f.airspeed = speed;
              f.roll = roll * deg;
              f.pitch = pitch * deg;
              f.w_cam = Eigen::Vector3d(0.6, -0.3, 0.74).normalized() * rate * deg;
              f.R_cam_imu = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
              if (distorted) f.dist = {-0.25, 0.07, 0.001, -0.0005, -0.01};
              for (const auto mode : {AltitudeAggregation::thesis_mean, AltitudeAggregation::median,
                                      AltitudeAggregation::ground_plane_ls}) {
                const Result r = estimate(f, mode);
                ASSERT_TRUE(r.altitude) << "h " << h << " roll " << roll << " mode " << to_string(mode);
                EXPECT_NEAR(*r.altitude, h, 0.01 * h)
                    << "h " << h << " speed " << speed << " roll " << roll << " pitch " << pitch << " rate " << rate
                    << (distorted ? " distorted" : "") << " mode " << to_string(mode);
                ++cases;
              }
            }
          }
        }
      }
    }
  }
  EXPECT_EQ(cases, 2 * 4 * 2 * 4 * 2 * 2 * 3);
}

TEST(AltitudeEstimator, GroundPlaneLeastSquaresUnderPixelNoise) {
  // 0.5 px of noise on every end point, at 20 m: ground-plane-ls within 5 %; the others reported.
  test::ExactFlight f;
  f.altitude_m = 20;
  f.airspeed = 16;
  f.roll = 10 * deg;
  f.w_cam = Eigen::Vector3d(0.1, 0.4, -0.2);
  double worst_ls = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    for (const auto mode :
         {AltitudeAggregation::thesis_mean, AltitudeAggregation::median, AltitudeAggregation::ground_plane_ls}) {
      const Result r = estimate(f, mode, 0.5, seed);
      ASSERT_TRUE(r.altitude);
      const double error = std::abs(*r.altitude - 20) / 20;
      if (seed == 1)
        std::printf("0.5 px noise at 20 m, %-16s: %.2f %% error\n", std::string(to_string(mode)).c_str(), 100 * error);
      if (mode == AltitudeAggregation::ground_plane_ls) worst_ls = std::max(worst_ls, error);
    }
  }
  std::printf("ground-plane-ls worst over 20 noise draws: %.2f %%\n", 100 * worst_ls);
  EXPECT_LT(worst_ls, 0.05);
}

TEST(AltitudeEstimator, UnobservableCasesGiveNoAltitude) {
  test::ExactFlight f;
  AltitudeEstimator estimator;
  DerotatedFlow empty;
  EXPECT_FALSE(estimator.estimate(empty, {15, 0, 0}).valid());
  // Zero airspeed: no translation, no depth.
  const auto exact = test::make_exact_flow(f);
  const CameraModel cam = test::camera_of(f);
  std::vector<std::uint32_t> all(exact.flow.vectors.size());
  std::iota(all.begin(), all.end(), 0u);
  DerotatedFlow d;
  SphericalDerotator(cam).derotate(exact.flow, all, *GyroIntegrator().rotation(exact.imu, f.t_from, f.t_to), d);
  EXPECT_FALSE(estimator.estimate(d, {0, 0, 0}).valid());
  EXPECT_TRUE(estimator.estimate(d, {15, 0, 0}).valid());
  // Rolled 90 degrees with a 45 degree tilt the camera looks at the horizon: rays are rejected.
  const auto sideways = estimator.estimate(d, {15, 90 * deg, 0});
  EXPECT_LT(sideways.features_used, static_cast<int>(d.vectors.size()));
}

/// A static point of flat ground `altitude` below a level camera (tilt `tilt_deg`), seen at
/// `depression` below the horizon and `azimuth` right of the nose (degrees), its exact
/// translational flow for the body velocity `v_body`, and that flow `stretch` times as long
/// (its pixels as a 222 px focal length shows it over 20 ms).
DerotatedVector ground_point(double altitude, double tilt_deg, const Eigen::Vector3d& v_body, double depression,
                             double azimuth, double stretch = 1) {
  const Eigen::Matrix3d R_world_cam = R_world_body(0, 0) * R_body_cam(tilt_deg * deg);
  const Eigen::Vector3d ray_world(std::cos(depression * deg) * std::cos(azimuth * deg),
                                  std::cos(depression * deg) * std::sin(azimuth * deg), std::sin(depression * deg));
  DerotatedVector v;
  v.direction = R_world_cam.transpose() * ray_world;
  const double distance = altitude / ray_world.z();
  const Eigen::Vector3d V = R_body_cam(tilt_deg * deg).transpose() * v_body;
  v.flow = -stretch * (V - V.dot(v.direction) * v.direction) / distance;
  v.displacement_px = cv::Point2f(static_cast<float>(222 * 0.02 * v.flow.norm()), 0);
  return v;
}

TEST(AltitudeEstimator, TrackingNoiseAcrossTheFlowDoesNotShortenTheDepth) {
  // Exact flow at 20 m, each vector then moved across itself by half its length, left and right
  // in turn: a zero-mean error that lengthens every vector by sqrt(1.25). The flow's component
  // along the direction the velocity predicts is still exact; its length reads 1/sqrt(1.25) low.
  const Eigen::Vector3d v_body(15, 0, 1);
  DerotatedFlow flow;
  for (int i = 0; i < 40; ++i) {
    DerotatedVector v = ground_point(20, 45, v_body, 25 + i, -30 + 1.5 * i);
    const Eigen::Vector3d across = v.direction.cross(v.flow).normalized();
    v.flow += (i % 2 == 0 ? 0.5 : -0.5) * v.flow.norm() * across;
    flow.vectors.push_back(v);
  }
  // (Half the length across turns a vector 27 degrees: the direction gate, off here, drops that.)
  const FlightState known{15, 0, 0, v_body, 0};
  for (const double weigh : {0.0, 2.0}) {
    AltitudeEstimator projected({.project_flow = true, .max_flow_angle_deg = 0, .min_feature_flow_px = weigh});
    const AltitudeEstimate along = projected.estimate(flow, known);
    ASSERT_TRUE(along.altitude_m);
    EXPECT_NEAR(*along.altitude_m, 20, 1e-9);
    AltitudeEstimator thesis({.project_flow = false, .max_flow_angle_deg = 0, .min_feature_flow_px = weigh});
    const AltitudeEstimate length = thesis.estimate(flow, known);
    ASSERT_TRUE(length.altitude_m);
    EXPECT_NEAR(*length.altitude_m, 20 / std::sqrt(1.25), 1e-9);
  }
  // A vector flowing against the predicted direction says nothing of the depth: dropped.
  flow.vectors.push_back(ground_point(20, 45, v_body, 40, 10, -1));
  AltitudeEstimator projected({.project_flow = true, .max_flow_angle_deg = 0});
  EXPECT_EQ(projected.estimate(flow, known).features_used, 40);
}

/// `v` turned by `angle_deg` about its ray and its length times `stretch`, its pixels alike.
DerotatedVector turned(DerotatedVector v, double angle_deg, double stretch = 1) {
  const double a = angle_deg * deg;
  v.flow = stretch * (std::cos(a) * v.flow + std::sin(a) * v.direction.cross(v.flow));
  v.displacement_px = cv::Point2f(static_cast<float>(222 * 0.02 * v.flow.norm()), 0);
  return v;
}

TEST(AltitudeEstimator, TracksTurnedFromThePredictedFlowAreDropped) {
  // 40 exact tracks at 20 m, and 50 that LK made on sparse ground: turned 30-150 degrees either
  // way from the flow, twice as long. With the direction known, the turned ones are dropped and
  // the altitude is exact; kept, they are the median and put the ground near.
  const Eigen::Vector3d v_body(15, 0, 1);
  DerotatedFlow flow;
  for (int i = 0; i < 40; ++i) flow.vectors.push_back(ground_point(20, 45, v_body, 30 + 0.75 * i, -30 + 1.5 * i));
  for (int i = 0; i < 50; ++i) {
    const double angle = (30 + 2.4 * i) * (i % 2 == 0 ? 1 : -1);
    flow.vectors.push_back(turned(ground_point(20, 45, v_body, 35 + 0.4 * i, -25 + i), angle, 2));
  }
  const FlightState known{15, 0, 0, v_body, 0};
  AltitudeEstimator gated;
  const AltitudeEstimate g = gated.estimate(flow, known);
  ASSERT_TRUE(g.altitude_m);
  EXPECT_EQ(g.features_used, 40);
  EXPECT_NEAR(*g.altitude_m, 20, 1e-9);
  AltitudeEstimator open({.max_flow_angle_deg = 0});
  const AltitudeEstimate o = open.estimate(flow, known);
  ASSERT_TRUE(o.altitude_m);
  EXPECT_EQ(o.features_used, 90);
  EXPECT_LT(*o.altitude_m, 15);
  // On the nose the direction is not known well enough to judge a track by: all are kept.
  FlightState nose = known;
  nose.angle_of_attack_sigma_deg = 3;
  EXPECT_EQ(gated.estimate(flow, nose).features_used, 90);

  // The gate's edges: 14 degrees is kept and 16 dropped (a track of 2.5 px, 0.6 px across at
  // 14); a short track turned 20 degrees is kept while it lies under 0.5 px across.
  const DerotatedVector exact = ground_point(20, 45, v_body, 40, 0, 2);
  const auto used = [&](const DerotatedVector& v) {
    DerotatedFlow one;
    one.vectors.assign(3, v);
    return gated.estimate(one, known).features_used;
  };
  const double px = exact.displacement_px.x;
  ASSERT_GT(px, 2.2);
  EXPECT_EQ(used(turned(exact, 14)), 3);
  EXPECT_EQ(used(turned(exact, -16)), 0);
  EXPECT_EQ(used(turned(exact, 20)), 0);
  EXPECT_EQ(used(turned(exact, 20, 1.2 / px)), 3);   // 1.2 px long, 0.41 px across
  EXPECT_EQ(used(turned(exact, 180)), 0);            // against the flow
  EXPECT_EQ(used(turned(exact, 180, 0.4 / px)), 3);  // 0.4 px against it: within LK's noise
  // Without its pixels (a vector not from a tracker), or with them not finite: the angle alone.
  for (const float no_pixels : {0.0F, std::numeric_limits<float>::quiet_NaN()}) {
    DerotatedVector within = turned(exact, 14, 0.1 / px), beyond = turned(exact, -16, 0.1 / px);
    within.displacement_px = beyond.displacement_px = cv::Point2f(no_pixels, no_pixels);
    EXPECT_EQ(used(within), 3) << no_pixels;
    EXPECT_EQ(used(beyond), 0) << no_pixels;
  }
}

TEST(AltitudeEstimator, TheWeighedMedianTrustsTheFeaturesThatShowMostFlow) {
  // A bank's view: 60 far, grazing rays (10-20 degrees below the horizon, 0.2-1.1 px of flow)
  // that the tracker reads 20 % long, and 40 near ones (50-70 degrees, 2-3 px) read exactly.
  // The plain median is the far rays' 20 / 1.2; weighed, the near rays carry it.
  const Eigen::Vector3d v_body(15, 0, 0);
  DerotatedFlow flow;
  for (int i = 0; i < 60; ++i) flow.vectors.push_back(ground_point(20, 45, v_body, 10 + i / 6.0, 20 + i, 1.2));
  for (int i = 0; i < 40; ++i) flow.vectors.push_back(ground_point(20, 45, v_body, 50 + i / 2.0, -20 + i));
  const FlightState known{15, 0, 0, v_body, 0};
  AltitudeEstimator weighed;
  const AltitudeEstimate w = weighed.estimate(flow, known);
  ASSERT_TRUE(w.altitude_m);
  EXPECT_NEAR(*w.altitude_m, 20, 1e-9);
  AltitudeEstimator plain({.min_feature_flow_px = 0});
  const AltitudeEstimate p = plain.estimate(flow, known);
  ASSERT_TRUE(p.altitude_m);
  EXPECT_NEAR(*p.altitude_m, 20 / 1.2, 1e-9);
  // The near rays agree exactly and carry the weighed spread: only the 1.5 % floor is left.
  EXPECT_NEAR(w.sigma_m, 20 * 0.015, 1e-9);
  // A direction as uncertain as the nose's priors is not known: the plain median again.
  FlightState nose = known;
  nose.angle_of_attack_sigma_deg = 3;
  nose.sideslip_sigma_deg = 10;
  const AltitudeEstimate n = weighed.estimate(flow, nose);
  ASSERT_TRUE(n.altitude_m);
  EXPECT_NEAR(*n.altitude_m, 20 / 1.2, 1e-9);
  // Without the pixels' displacements no feature shows flow: all count alike, sigma finite.
  for (DerotatedVector& v : flow.vectors) v.displacement_px = {};
  const AltitudeEstimate z = weighed.estimate(flow, known);
  ASSERT_TRUE(z.altitude_m);
  EXPECT_NEAR(*z.altitude_m, 20 / 1.2, 1e-9);
  EXPECT_TRUE(std::isfinite(z.sigma_m));
}

TEST(AltitudeEstimator, WeighedWithEveryFlowAboveTheKneeItIsThePlainMedian) {
  // 40 near rays (2-3 px), their flows scaled by 0.9..1.095 in turn: every weight is 1,
  // so the weighed median and its sigma (the weighted MAD, the effective count 40) are the
  // plain ones, an even count's median midway between the middle two included.
  const Eigen::Vector3d v_body(15, 0, 0);
  DerotatedFlow flow;
  for (int i = 0; i < 40; ++i) {
    flow.vectors.push_back(ground_point(20, 45, v_body, 50 + i / 2.0, -20 + i, 0.9 + 0.005 * ((i * 17) % 40)));
  }
  const FlightState known{15, 0, 0, v_body, 0};
  AltitudeEstimator weighed, plain({.min_feature_flow_px = 0});
  const AltitudeEstimate w = weighed.estimate(flow, known), p = plain.estimate(flow, known);
  ASSERT_TRUE(w.altitude_m && p.altitude_m);
  EXPECT_NEAR(*w.altitude_m, *p.altitude_m, 1e-12);
  EXPECT_GT(p.sigma_m, 20 * 0.015 * 1.05);  // the spread shows above the floor
  EXPECT_NEAR(w.sigma_m, p.sigma_m, 1e-12);
}

TEST(AltitudeEstimator, NamesParseAndConfigIsChecked) {
  EXPECT_EQ(parse_altitude_aggregation("ground-plane-ls"), AltitudeAggregation::ground_plane_ls);
  EXPECT_THROW(parse_altitude_aggregation("mode"), ConfigError);
  EXPECT_THROW(AltitudeEstimator({.tilt_deg = 100}), ConfigError);
  EXPECT_THROW(AltitudeEstimator({.min_features = 0}), ConfigError);
  EXPECT_THROW(AltitudeEstimator({.min_feature_flow_px = -1}), ConfigError);
  EXPECT_THROW(AltitudeEstimator({.known_direction_sigma_deg = -1}), ConfigError);
}

}  // namespace
}  // namespace evalt
