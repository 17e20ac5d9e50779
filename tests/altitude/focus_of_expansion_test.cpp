#include "evalt/altitude/focus_of_expansion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Geometry>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / std::numbers::pi;
}

/// Static points seen by a camera moving with `velocity` (camera frame), rotation removed:
/// the exact spherical flow d' = -(V - (V.d) d) / |P|, with tangent noise of `noise` times
/// each vector's own size and a fraction `outliers` of vectors pointing anywhere.
DerotatedFlow flow_towards(const Eigen::Vector3d& velocity, double noise, double outliers, unsigned seed,
                           int count = 150) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> lateral(-0.6, 0.6), depth(8, 40), u(0, 1);
  std::normal_distribution<double> gauss(0, 1);
  DerotatedFlow flow;
  for (int i = 0; i < count; ++i) {
    // One draw per statement: the order of a constructor's arguments is the compiler's.
    const double z = depth(rng), x = lateral(rng) * z, y = lateral(rng) * z;
    const Eigen::Vector3d P(x, y, z);
    DerotatedVector v;
    v.direction = P.normalized();
    const Eigen::Vector3d& d = v.direction;
    v.flow = -(velocity - velocity.dot(d) * d) / P.norm();
    const double size = v.flow.norm();
    const double n0 = gauss(rng), n1 = gauss(rng), n2 = gauss(rng);
    Eigen::Vector3d n(n0, n1, n2);
    if (u(rng) < outliers) n *= 5 / noise;  // anywhere, several times its own size
    n -= n.dot(d) * d;
    v.flow += noise * size * n;
    flow.vectors.push_back(v);
  }
  return flow;
}

TEST(FocusOfExpansion, NoiseFreeFlowGivesTheExactDirectionInsideOrOutsideTheImage) {
  FocusOfExpansion foe;
  // Forward and down into the image; crabbed 13 degrees; and along the image plane (the
  // focus of expansion far outside the image, as a 45-degree camera sees level flight).
  for (const Eigen::Vector3d& v : {Eigen::Vector3d(0.1, -0.3, 1), Eigen::Vector3d(0.23, -0.7, 0.7),
                                   Eigen::Vector3d(1, 0.05, 0.02), Eigen::Vector3d(-0.2, 0.9, -0.4)}) {
    const Eigen::Vector3d V = 15 * v.normalized();
    const TravelDirection t = foe.estimate(flow_towards(V, 0, 0, 1));
    ASSERT_TRUE(t.valid);
    EXPECT_LT(angle_deg(t.direction_cam, V), 1e-6) << v.transpose();
    EXPECT_LT(t.sigma_deg, 1e-3);
    EXPECT_EQ(t.vectors_used, 150);
  }
}

TEST(FocusOfExpansion, NoisyFlowWithOutliersStaysWithinItsSigma) {
  // 5 % tangent noise per vector and 20 % outliers, 50 slices: the error stays under 2
  // degrees and within 3 sigma on at least 90 % of them (measured: 1.53, 45 of 50). The noise
  // here grows with each vector's size, which the fit's model (the same noise in pixels for
  // every vector, as LK's) does not assume; the test below has LK's kind.
  FocusOfExpansion foe;
  const Eigen::Vector3d V = 15 * Eigen::Vector3d(0.7, -0.1, 0.7).normalized();
  int within = 0;
  double worst = 0;
  for (unsigned seed = 1; seed <= 50; ++seed) {
    const TravelDirection t = foe.estimate(flow_towards(V, 0.05, 0.2, seed));
    ASSERT_TRUE(t.valid);
    const double error = angle_deg(t.direction_cam, V);
    worst = std::max(worst, error);
    within += error <= 3 * t.sigma_deg ? 1 : 0;
  }
  std::printf("worst error %.2f degrees; within 3 sigma on %d of 50\n", worst, within);
  EXPECT_LT(worst, 2.0);
  EXPECT_GE(within, 45);
}

/// Level flight seen by a camera 45 degrees down: the focus lies 45 degrees above the optical
/// axis, far outside the image. LK's noise is the same in pixels for every vector: `noise`
/// times the median flow, per axis.
DerotatedFlow level_flight(double alpha_deg, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::normal_distribution<double> gauss(0, 1);
  const double a = alpha_deg * std::numbers::pi / 180, tilt = std::numbers::pi / 4;
  // The velocity in the camera frame (x right, y down, z forward): alpha below the nose, which
  // is 45 degrees above the optical axis.
  const Eigen::Vector3d V = 16 * Eigen::Vector3d(0, -std::sin(tilt - a), std::cos(tilt - a));
  DerotatedFlow flow;
  std::vector<double> sizes;
  for (int i = 0; i < 150; ++i) {
    const double across = u(rng) * 1.4, down = u(rng) * 1.05;
    const Eigen::Vector3d ray = Eigen::Vector3d(across, down, 1).normalized();
    // The ground 18 m below: the range from the ray's depression below the horizon.
    const double depression = std::asin(std::sin(tilt) * ray.z() + std::cos(tilt) * ray.y());
    DerotatedVector v;
    v.direction = ray;
    v.flow = -(V - V.dot(ray) * ray) * std::sin(depression) / 18;
    sizes.push_back(v.flow.norm());
    flow.vectors.push_back(v);
  }
  std::nth_element(sizes.begin(), sizes.begin() + 75, sizes.end());
  for (DerotatedVector& v : flow.vectors) {
    const double n0 = gauss(rng), n1 = gauss(rng), n2 = gauss(rng);
    Eigen::Vector3d n(n0, n1, n2);
    n -= n.dot(v.direction) * v.direction;
    v.flow += noise * sizes[75] * n;
  }
  return flow;
}

/// The angle of attack that a camera-frame direction of travel says, degrees.
double seen_angle_of_attack_deg(const Eigen::Vector3d& d) {
  const double tilt = std::numbers::pi / 4;
  return (tilt - std::atan2(-d.y(), d.z())) * 180 / std::numbers::pi;
}

TEST(FocusOfExpansion, AFocusFarOutsideTheImageIsNotPulledTowardsTheFeatures) {
  // LK's noise of about 0.6 px against 7 px of flow: the fit of the unit plane normals put the
  // focus about 2 degrees too close to the image (measured on a simulated s-turn); weighting
  // each vector's flow across its plane by its own size does not.
  FocusOfExpansion foe;
  EXPECT_NEAR(seen_angle_of_attack_deg(foe.estimate(level_flight(2, 0, 1)).direction_cam), 2, 1e-9);
  double sum = 0;
  int n = 0, within = 0;
  for (unsigned seed = 1; seed <= 200; ++seed) {
    const TravelDirection t = foe.estimate(level_flight(2, 0.6 / 7, seed));
    if (!t.valid) continue;
    const double error = seen_angle_of_attack_deg(t.direction_cam) - 2;
    sum += error;
    within += std::abs(error) <= 2 * t.sigma_deg ? 1 : 0;
    ++n;
  }
  ASSERT_GE(n, 190);
  std::printf("mean error %.3f degrees over %d slices, %d within 2 sigma\n", sum / n, n, within);
  EXPECT_LT(std::abs(sum / n), 0.15);
  EXPECT_GE(within, n * 85 / 100);
}

TEST(FocusOfExpansion, OneHugeOrBrokenVectorCannotFlipTheDirection) {
  FocusOfExpansion foe;
  const Eigen::Vector3d V = 15 * Eigen::Vector3d(0.1, -0.3, 1).normalized();
  DerotatedFlow flow = flow_towards(V, 0, 0, 1);
  flow.vectors[0].flow *= -1e6;  // along v, a million times the others
  flow.vectors[1].flow = Eigen::Vector3d::Constant(std::nan(""));
  const TravelDirection t = foe.estimate(flow);
  ASSERT_TRUE(t.valid);
  EXPECT_LT(angle_deg(t.direction_cam, V), 1e-6);
}

TEST(FocusOfExpansion, TooFewVectorsOrNoFlowIsNoDirection) {
  FocusOfExpansion foe;
  EXPECT_FALSE(foe.estimate(flow_towards(Eigen::Vector3d(0, 0, 15), 0, 0, 1, 5)).valid);
  DerotatedFlow still = flow_towards(Eigen::Vector3d(0, 0, 15), 0, 0, 1);
  for (DerotatedVector& v : still.vectors) v.flow.setZero();
  EXPECT_FALSE(foe.estimate(still).valid);
  // Flow without translation (pure noise) meets no direction, however many vectors.
  std::mt19937 rng(3);
  std::normal_distribution<double> gauss(0, 1);
  DerotatedFlow noise = flow_towards(Eigen::Vector3d(0, 0, 15), 0, 0, 1, 2000);
  for (DerotatedVector& v : noise.vectors) {
    const double n0 = gauss(rng), n1 = gauss(rng), n2 = gauss(rng);
    v.flow = Eigen::Vector3d(n0, n1, n2);
    v.flow -= v.flow.dot(v.direction) * v.direction;
  }
  EXPECT_FALSE(foe.estimate(noise).valid);
  EXPECT_THROW(FocusOfExpansion({.min_vectors = 2}), ConfigError);
  EXPECT_THROW(FocusOfExpansion({.max_residual_deg = 0}), ConfigError);
  EXPECT_THROW(FocusOfExpansion({.iterations = 0}), ConfigError);
}

}  // namespace
}  // namespace evalt
