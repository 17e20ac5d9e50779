// The velocity over the altitude fitted to the flow of flat ground, the truth from projected
// 3-D points (the central difference of each ground point's unit direction, Eigen alone).
#include "evalt/altitude/ground_plane_motion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Geometry>

#include "evalt/core/error.hpp"
#include "evalt/geometry/frames.hpp"

namespace evalt {
namespace {

constexpr double deg = std::numbers::pi / 180;

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) / deg;
}

struct Scene {
  Eigen::Matrix3d R_world_cam;
  Eigen::Vector3d v_world;  // m/s, NED
  double height;            // m above the ground z = 0
  Eigen::Vector3d v_cam() const { return R_world_cam.transpose() * v_world; }
  Eigen::Vector3d down_cam() const { return R_world_cam.transpose().col(2); }
};

/// Banked by `bank`, pitched by `pitch`, heading north, the camera 45 degrees below the nose
/// (the pose only places the scene: the truth is the projection's own); the velocity
/// `climb` above the horizon and `crab` to the right of the heading.
Scene scene(double bank, double pitch, double climb, double crab, double height = 18, double speed = 16) {
  const Eigen::Matrix3d R_world_body =
      (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(bank, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  const Eigen::Vector3d v =
      speed * Eigen::Vector3d(std::cos(climb) * std::cos(crab), std::cos(climb) * std::sin(crab), -std::sin(climb));
  return {R_world_body * R_body_cam(45 * deg), v, height};
}

/// Rays across a 90 degree field of view; those that meet the ground give a vector, seen from
/// -dt/2 and +dt/2 without rotation. `noise`: tangent noise per component, 1/s; `outliers`: the
/// share of vectors replaced by flow pointing anywhere.
DerotatedFlow ground_flow(const Scene& s, double noise = 0, double outliers = 0, unsigned seed = 1, int count = 150) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> across(-1, 1), u(0, 1);
  std::normal_distribution<double> gauss(0, 1);
  const Eigen::Vector3d camera(0, 0, -s.height);
  const double dt = 1e-4;
  DerotatedFlow flow;
  while (static_cast<int>(flow.vectors.size()) < count) {
    const double x = across(rng), y = across(rng);
    const Eigen::Vector3d ray_world = s.R_world_cam * Eigen::Vector3d(x, y, 1);
    if (!(ray_world.normalized().z() > 0.1)) continue;
    const Eigen::Vector3d ground = camera + (s.height / ray_world.z()) * ray_world;
    const auto seen = [&](double t) {
      return (s.R_world_cam.transpose() * (ground - (camera + t * s.v_world))).normalized().eval();
    };
    DerotatedVector v;
    v.direction = seen(0);
    v.flow = (seen(dt / 2) - seen(-dt / 2)) / dt;
    Eigen::Vector3d n(gauss(rng), 0, 0);
    n.y() = gauss(rng);
    n.z() = gauss(rng);
    n -= n.dot(v.direction) * v.direction;
    if (u(rng) < outliers) {
      v.flow = 2 * n;
    } else {
      v.flow += noise * n;
    }
    flow.vectors.push_back(v);
  }
  return flow;
}

TEST(GroundPlaneMotion, NoiseFreeFlowGivesTheExactVelocityOverTheAltitudeAtAnyAttitude) {
  // Level; a skidding 45 degree bank that keeps 2 degrees of pitch; a 60 degree bank (the far
  // side grazing); climbing and crabbed in a descent; at 3 m.
  const Scene scenes[] = {scene(0, 3 * deg, 0, 0),
                          scene(45 * deg, 2 * deg, 0, 0),
                          scene(-60 * deg, 5 * deg, 0, 0),
                          scene(20 * deg, 10 * deg, 8 * deg, 0),
                          scene(-10 * deg, -2 * deg, -6 * deg, 12 * deg),
                          scene(0, 0, -3 * deg, 0, 3)};
  for (const Scene& s : scenes) {
    GroundPlaneMotion fit;
    const TravelDirection t = fit.estimate(ground_flow(s), s.down_cam());
    ASSERT_TRUE(t.valid);
    // The central difference's own error is all the residual there is, and not normal: the
    // biweight drops its tail, which changes nothing.
    EXPECT_GE(t.vectors_used, 100);
    EXPECT_LT(angle_deg(t.direction_cam, s.v_cam()), 1e-5);
    EXPECT_NEAR(fit.velocity_over_altitude().norm(), s.v_world.norm() / s.height, 1e-6 * s.v_world.norm() / s.height);
    EXPECT_LT(t.sigma_deg, 1e-3);
  }
}

TEST(GroundPlaneMotion, TheSidesOfASkiddingTurnAreSeen) {
  // The body keeps its 2 degrees of pitch in a 40 degree bank and flies level: the air meets it
  // asin(sin 40 sin 2) = 1.29 degrees from the side, the sign of the bank.
  for (const double bank : {40 * deg, -40 * deg}) {
    const Scene s = scene(bank, 2 * deg, 0, 0);
    GroundPlaneMotion fit;
    const TravelDirection t = fit.estimate(ground_flow(s, 0.002, 0, 3), s.down_cam());
    ASSERT_TRUE(t.valid);
    const Eigen::Vector3d d_body = R_body_cam(45 * deg) * t.direction_cam;
    const double beta = std::asin(std::sin(bank) * std::sin(2 * deg)) / deg;
    EXPECT_NEAR(std::asin(d_body.y()) / deg, beta, std::min(0.1, 3 * t.sigma_deg)) << t.sigma_deg;
  }
}

TEST(GroundPlaneMotion, NoisyFlowWithOutliersIsCoveredByItsSigma) {
  // 0.05 1/s of noise per component (a pixel's error over a 20 ms slice at 1000 px of focal
  // length) against flows of 0.3-1.5 1/s, 10 % of the vectors anywhere.
  int within = 0, trials = 0;
  double worst = 0;  // sigmas
  for (unsigned seed = 1; seed <= 200; ++seed) {
    const Scene s = scene((seed % 7) * 10 * deg - 30 * deg, 3 * deg, 0, (seed % 5) * 2 * deg);
    GroundPlaneMotion fit;
    const TravelDirection t = fit.estimate(ground_flow(s, 0.05, 0.1, seed), s.down_cam());
    ASSERT_TRUE(t.valid) << seed;
    const double error = angle_deg(t.direction_cam, s.v_cam());
    worst = std::max(worst, error / t.sigma_deg);
    within += error <= 2 * t.sigma_deg ? 1 : 0;
    ++trials;
  }
  // Two dimensions at the larger axis' sigma: at least 1 - exp(-2) = 86 % within 2 sigma.
  EXPECT_GE(within, 0.82 * trials);
  // Nor more than one dimension's 95.4 %: a sigma too wide by sqrt(2) puts 197 of 200 there.
  EXPECT_LE(within, 0.96 * trials);
  EXPECT_LT(worst, 5.0) << within << " of " << trials;
}

TEST(GroundPlaneMotion, RaysAboveTheHorizonAreNotUsed) {
  const Scene s = scene(50 * deg, 2 * deg, 0, 0);
  DerotatedFlow flow = ground_flow(s);
  // Twenty vectors of sky, where the plane has no depth: their flow is anything.
  DerotatedFlow sky;
  for (int i = 0; i < 20; ++i) {
    DerotatedVector v;
    v.direction = (s.R_world_cam.transpose() * Eigen::Vector3d(1, 0.05 * i, -0.3)).normalized();
    v.flow = Eigen::Vector3d(0.5, -0.5, 0.2);
    v.flow -= v.flow.dot(v.direction) * v.direction;
    flow.vectors.push_back(v);
    sky.vectors.push_back(v);
  }
  GroundPlaneMotion fit;
  const TravelDirection t = fit.estimate(flow, s.down_cam());
  ASSERT_TRUE(t.valid);
  EXPECT_LE(t.vectors_used, 150);
  EXPECT_LT(angle_deg(t.direction_cam, s.v_cam()), 1e-5);
  // Alone they are no evidence at all.
  EXPECT_FALSE(fit.estimate(sky, s.down_cam()).valid);
}

TEST(GroundPlaneMotion, TooFewVectorsNoFlowOrNoGroundIsNoDirection) {
  const Scene s = scene(0, 3 * deg, 0, 0);
  GroundPlaneMotion fit;
  EXPECT_FALSE(fit.estimate(ground_flow(s, 0, 0, 1, 5), s.down_cam()).valid);
  DerotatedFlow still = ground_flow(s);
  for (DerotatedVector& v : still.vectors) v.flow.setZero();
  EXPECT_FALSE(fit.estimate(still, s.down_cam()).valid);
  // Pure noise fits no plane's motion.
  EXPECT_FALSE(fit.estimate(ground_flow(s, 0, 1, 2, 500), s.down_cam()).valid);
  // The ground behind the camera: no ray meets it.
  EXPECT_FALSE(fit.estimate(ground_flow(s), -s.down_cam()).valid);
  EXPECT_FALSE(fit.estimate(ground_flow(s), Eigen::Vector3d::Constant(std::nan(""))).valid);
  EXPECT_THROW(GroundPlaneMotion({.min_vectors = 2}), ConfigError);
  EXPECT_THROW(GroundPlaneMotion({.iterations = 0}), ConfigError);
  EXPECT_THROW(GroundPlaneMotion({.max_residual_deg = 0}), ConfigError);
  EXPECT_THROW(GroundPlaneMotion({.min_depression_deg = 90}), ConfigError);
}

}  // namespace
}  // namespace evalt
