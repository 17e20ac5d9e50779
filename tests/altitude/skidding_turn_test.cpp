// Exact flow in a skidding turn, worked out here with Eigen alone (neither the simulator's nor the
// estimator's code makes the truth): a body in a 40 degree bank that keeps its 2 degrees of pitch
// flies level, so the air meets it about 1.3 degrees from the side. The direction of travel from
// the flow must see that sideslip; the altitude along it is exact, and the altitude along a
// velocity assumed in the body's x-z plane is off by what the geometry predicts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>

#include "evalt/altitude/altitude_estimator.hpp"
#include "evalt/altitude/focus_of_expansion.hpp"

namespace evalt {
namespace {

constexpr double deg = std::numbers::pi / 180;
constexpr double height = 18, speed = 16;  // m above flat ground, m/s (no wind: air = ground velocity)

/// docs/method.md, "Frames, signs and time": a camera on the nose tilted `tilt` below body x.
Eigen::Matrix3d camera_to_body(double tilt) {
  const double s = std::sin(tilt), c = std::cos(tilt);
  Eigen::Matrix3d R;
  R << 0, -s, c,  //
      1, 0, 0,    //
      0, c, s;
  return R;
}

struct Skid {
  double bank, pitch;
  Eigen::Matrix3d R_world_body, R_body_cam;
  Eigen::Vector3d v_world;  // m/s, NED
  Eigen::Vector3d v_body() const { return R_world_body.transpose() * v_world; }
  Eigen::Vector3d v_cam() const { return R_body_cam.transpose() * v_body(); }
};

/// Heading north, pitch then bank (NED, ZYX), the velocity level along the heading.
Skid skid(double bank, double pitch) {
  Skid s{bank, pitch, {}, camera_to_body(45 * deg), Eigen::Vector3d(speed, 0, 0)};
  s.R_world_body = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                   Eigen::AngleAxisd(bank, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return s;
}

/// A 7 x 7 grid of rays in the middle of the image, each met on the ground at t = 0, seen from
/// -dt/2 and +dt/2 without rotation: the central difference of the unit directions is the
/// translational flow on the sphere to O(dt^2).
DerotatedFlow exact_flow(const Skid& s) {
  const Eigen::Matrix3d R_world_cam = s.R_world_body * s.R_body_cam;
  const Eigen::Vector3d camera(0, 0, -height);
  const double dt = 1e-4;
  DerotatedFlow flow;
  for (int i = -3; i <= 3; ++i) {
    for (int j = -3; j <= 3; ++j) {
      const Eigen::Vector3d ray_world = R_world_cam * Eigen::Vector3d(0.12 * i, 0.1 * j, 1);
      const Eigen::Vector3d ground = camera + (height / ray_world.z()) * ray_world;  // z = 0
      const auto seen = [&](double t) {
        return (R_world_cam.transpose() * (ground - (camera + t * s.v_world))).normalized().eval();
      };
      DerotatedVector v;
      v.index = static_cast<std::uint32_t>(flow.vectors.size());
      v.direction = seen(0);
      v.flow = (seen(dt / 2) - seen(-dt / 2)) / dt;
      flow.vectors.push_back(v);
    }
  }
  return flow;
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) / deg;
}

TEST(SkiddingTurn, TheFlowsDirectionOfTravelHasTheSideslip) {
  for (const double bank : {40 * deg, -40 * deg}) {
    const Skid s = skid(bank, 2 * deg);
    // The air in the body: (cos theta, sin phi sin theta, cos phi sin theta).
    const double beta = std::asin(s.v_body().y() / speed);
    EXPECT_NEAR(beta, std::asin(std::sin(bank) * std::sin(2 * deg)), 1e-12);
    EXPECT_NEAR(std::abs(beta) / deg, 1.29, 0.01);
    FocusOfExpansion foe;
    const TravelDirection t = foe.estimate(exact_flow(s));
    ASSERT_TRUE(t.valid);
    EXPECT_EQ(t.vectors_used, 49);
    EXPECT_LT(angle_deg(t.direction_cam, s.v_cam()), 1e-4);
    const Eigen::Vector3d d_body = s.R_body_cam * t.direction_cam;
    EXPECT_NEAR(std::asin(d_body.y()), beta, 1e-6);
    EXPECT_NEAR(std::atan2(d_body.z(), d_body.x()), std::atan2(s.v_body().z(), s.v_body().x()), 1e-6);
  }
}

TEST(SkiddingTurn, AltitudeIsExactAlongTheTrueDirectionAndOffAlongTheNosesPlane) {
  std::vector<double> tilt;  // per bank: the right column's altitude error less the left one's
  for (const double bank : {40 * deg, -40 * deg}) {
    const Skid s = skid(bank, 2 * deg);
    const DerotatedFlow flow = exact_flow(s);
    FocusOfExpansion foe;
    const TravelDirection t = foe.estimate(flow);
    ASSERT_TRUE(t.valid);
    AltitudeEstimator estimator;  // the median of the features' altitudes, the camera at 45 degrees
    FlightState along{.airspeed = speed, .roll = bank, .pitch = 2 * deg};
    along.velocity_body = speed * (s.R_body_cam * t.direction_cam);
    const AltitudeEstimate exact = estimator.estimate(flow, along);
    ASSERT_TRUE(exact.valid());
    EXPECT_EQ(exact.features_used, 49);
    EXPECT_NEAR(*exact.altitude_m, height, 1e-6 * height);

    // The same speed in the body's x-z plane at the true angle of attack alpha' (the sideslip
    // dropped), as `velocity_source: nose` with that angle of attack assumes. A feature's depth
    // is |V_perp| / |p| and its flow p = V_perp / D, so its altitude becomes
    // h |V'_perp| / |V_perp|: the median of those ratios, an odd count, is the expected error.
    const Eigen::Vector3d v = s.v_body();
    const double alpha = std::atan2(v.z(), v.x());
    AltitudeEstimator::Config config;
    config.angle_of_attack_deg = alpha / deg;
    AltitudeEstimator nose(config);
    const AltitudeEstimate off = nose.estimate(flow, {.airspeed = speed, .roll = bank, .pitch = 2 * deg});
    ASSERT_TRUE(off.valid());
    EXPECT_EQ(off.features_used, 49);
    const Eigen::Vector3d V = s.v_cam(), V_assumed = s.R_body_cam.transpose() *
                                                     (speed * Eigen::Vector3d(std::cos(alpha), 0, std::sin(alpha)));
    std::vector<double> ratios;
    for (const DerotatedVector& f : flow.vectors) {
      const Eigen::Vector3d& d = f.direction;
      ratios.push_back((V_assumed - V_assumed.dot(d) * d).norm() / (V - V.dot(d) * d).norm());
    }
    // Feature by feature, as the estimator kept them (all, in order).
    double lowest = 1, highest = 1;
    for (std::size_t i = 0; i < ratios.size(); ++i) {
      EXPECT_NEAR(nose.feature_altitudes()[i], height * ratios[i], 1e-6 * height) << i;
      lowest = std::min(lowest, ratios[i]);
      highest = std::max(highest, ratios[i]);
    }
    double right = 0, left = 0;
    for (int j = 0; j < 7; ++j) {
      left += ratios[static_cast<std::size_t>(j)] / 7;
      right += ratios[static_cast<std::size_t>(42 + j)] / 7;
    }
    tilt.push_back(right - left);
    std::nth_element(ratios.begin(), ratios.begin() + 24, ratios.end());
    const double expected = height * ratios[24];
    std::printf(
        "bank %+.0f degrees, sideslip %+.2f degrees: along the nose's plane the features' altitudes "
        "err by %+.2f %% .. %+.2f %%, their median by %+.3f %%\n",
        bank / deg, std::asin(v.y() / speed) / deg, 100 * (lowest - 1), 100 * (highest - 1),
        100 * (*off.altitude_m / height - 1));
    EXPECT_NEAR(*off.altitude_m, expected, 1e-6 * height);
  }
  // Each feature errs by about 2 %, one side of the image against the other, with the bank's
  // sign; over this symmetric grid the median nearly cancels it, a lopsided image would not.
  EXPECT_GT(std::abs(tilt[0]), 0.02);
  EXPECT_NEAR(tilt[0], -tilt[1], 1e-9);
}

}  // namespace
}  // namespace evalt
