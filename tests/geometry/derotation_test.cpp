#include "evalt/geometry/derotation.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <numbers>
#include <numeric>

#include "evalt/core/error.hpp"
#include "support/exact_camera.hpp"

namespace evalt {
namespace {

constexpr double deg = std::numbers::pi / 180;

using test::camera_of;

std::vector<std::uint32_t> all_of(const FlowField& flow) {
  std::vector<std::uint32_t> idx(flow.vectors.size());
  std::iota(idx.begin(), idx.end(), 0u);
  return idx;
}

DerotatedFlow run(DerotationMethod method, const test::ExactFlight& f, const test::ExactFlow& exact) {
  const CameraModel cam = camera_of(f);
  const auto rotation = GyroIntegrator({.R_cam_imu = cam.R_cam_imu}).rotation(exact.imu, f.t_from, f.t_to);
  EXPECT_TRUE(rotation);
  DerotatedFlow out;
  make_derotator(method, cam)->derotate(exact.flow, all_of(exact.flow), *rotation, out);
  return out;
}

/// Residual rotational flow: mean |p| over mean |w x d|.
double residual_fraction(const DerotatedFlow& out, const Eigen::Vector3d& w) {
  double residual = 0, rotational = 0;
  for (const auto& v : out.vectors) {
    residual += v.flow.norm();
    rotational += w.cross(v.direction).norm();
  }
  return residual / rotational;
}

TEST(Derotation, PureRotationAt150DegPerSecondAboutEachAxis) {
  for (const bool distorted : {false, true}) {
    for (int axis = 0; axis < 3; ++axis) {
      test::ExactFlight f;
      f.airspeed = 0;  // pure rotation
      f.t_to = f.t_from + 20'000;
      if (distorted) f.dist = {-0.25, 0.07, 0.001, -0.0005, -0.01};
      f.w_cam = Eigen::Vector3d::Unit(axis) * 150 * deg;
      const auto exact = test::make_exact_flow(f);
      ASSERT_GT(exact.flow.vectors.size(), 50u);
      const double planar = residual_fraction(run(DerotationMethod::planar, f, exact), f.w_cam);
      const double quaternion = residual_fraction(run(DerotationMethod::quaternion, f, exact), f.w_cam);
      const double spherical = residual_fraction(run(DerotationMethod::spherical, f, exact), f.w_cam);
      std::printf("150 deg/s about camera %c%s: residual planar %.4f %%, quaternion %.4f %%, spherical %.4f %%\n",
                  "xyz"[axis], distorted ? " (distorted)" : "", 100 * planar, 100 * quaternion, 100 * spherical);
      // Pixel coordinates are floats: a few 1e-5 of residual is their rounding.
      EXPECT_LT(spherical, 0.005);
      EXPECT_LT(quaternion, 0.005);
      if (axis != 2) {
        EXPECT_GT(planar, spherical);  // the third component matters off the optical axis
      }
    }
  }
}

TEST(Derotation, QuaternionStaysExactForLargeRotations) {
  test::ExactFlight f;
  f.airspeed = 0;
  f.t_to = f.t_from + 20'000;
  f.w_cam = Eigen::Vector3d(0.3, -1, 0.5).normalized() * 1000 * deg;  // 20 degrees over the interval
  const auto exact = test::make_exact_flow(f);
  ASSERT_GT(exact.flow.vectors.size(), 20u);
  const double quaternion = residual_fraction(run(DerotationMethod::quaternion, f, exact), f.w_cam);
  const double spherical = residual_fraction(run(DerotationMethod::spherical, f, exact), f.w_cam);
  std::printf("1000 deg/s over 20 ms: residual quaternion %.5f %%, spherical %.5f %%\n", 100 * quaternion,
              100 * spherical);
  EXPECT_LT(quaternion, 1e-4);
  EXPECT_LT(quaternion, spherical);
}

TEST(Derotation, ZeroRateLeavesTheFlowAlone) {
  test::ExactFlight f;
  const auto exact = test::make_exact_flow(f);
  const auto spherical = run(DerotationMethod::spherical, f, exact);
  const auto planar = run(DerotationMethod::planar, f, exact);
  const auto quaternion = run(DerotationMethod::quaternion, f, exact);
  ASSERT_EQ(spherical.vectors.size(), exact.flow.vectors.size());
  const CameraModel cam = camera_of(f);
  for (std::size_t i = 0; i < spherical.vectors.size(); ++i) {
    const auto& v = exact.flow.vectors[i];
    const Eigen::Vector3d chord = (cam.direction(v.end) - cam.direction(v.start)) / exact.flow.interval_s();
    EXPECT_LT((spherical.vectors[i].flow - chord).norm(), 1e-3 * chord.norm());
    EXPECT_LT((quaternion.vectors[i].flow - spherical.vectors[i].flow).norm(), 1e-9);
    EXPECT_LT((planar.vectors[i].flow - spherical.vectors[i].flow).norm(), 2e-3 * chord.norm());
    EXPECT_NEAR(quaternion.vectors[i].displacement_px.x, v.end.x - v.start.x, 1e-3);
  }
}

TEST(Derotation, TheThreeAgreeOnSmallRotations) {
  // Quaternion and spherical agree closely; planar differs from them by the perspective term
  // it leaves out, a (w x a)_z, which is proportional to the rate and so vanishes with it.
  const auto planar_gap = [](double scale) {
    test::ExactFlight f;
    f.w_cam = Eigen::Vector3d(0.02, -0.05, 0.03) * scale;
    f.t_to = f.t_from + 20'000;
    const auto exact = test::make_exact_flow(f);
    const auto spherical = run(DerotationMethod::spherical, f, exact);
    const auto quaternion = run(DerotationMethod::quaternion, f, exact);
    const auto planar = run(DerotationMethod::planar, f, exact);
    double gap = 0;
    for (std::size_t i = 0; i < spherical.vectors.size(); ++i) {
      const double n = spherical.vectors[i].flow.norm();
      EXPECT_LT((quaternion.vectors[i].flow - spherical.vectors[i].flow).norm(), 2e-3 * n) << i;
      gap += (planar.vectors[i].flow - spherical.vectors[i].flow).norm();
    }
    return gap / static_cast<double>(spherical.vectors.size());
  };
  const double gap = planar_gap(1.0), tenth = planar_gap(0.1), hundredth = planar_gap(0.01);
  std::printf("planar - spherical at 3.5 deg/s: %.2e, at a tenth: %.2e, at a hundredth: %.2e 1/s\n", gap, tenth,
              hundredth);
  EXPECT_NEAR(tenth, gap / 10, gap / 50);
  EXPECT_LT(hundredth, gap / 50);
}

TEST(Derotation, KeepsOnlyTheListedVectorsAndTheTimes) {
  test::ExactFlight f;
  const auto exact = test::make_exact_flow(f);
  const CameraModel cam = camera_of(f);
  const auto rotation = GyroIntegrator().rotation(exact.imu, f.t_from, f.t_to);
  DerotatedFlow out;
  const std::uint32_t kept[] = {2, 5, 7};
  SphericalDerotator(cam).derotate(exact.flow, kept, *rotation, out);
  ASSERT_EQ(out.vectors.size(), 3u);
  EXPECT_EQ(out.vectors[1].index, 5u);
  EXPECT_EQ(out.t_from, f.t_from);
  EXPECT_EQ(out.t_to, f.t_to);
  EXPECT_GT(out.mean_displacement_px(), 0);
}

TEST(Derotation, NamesParseAndBadNamesThrow) {
  EXPECT_EQ(parse_derotation_method("spherical"), DerotationMethod::spherical);
  EXPECT_EQ(to_string(parse_derotation_method("planar")), "planar");
  EXPECT_THROW(parse_derotation_method("euler"), ConfigError);
}

}  // namespace
}  // namespace evalt
