#pragma once
// Exact synthetic flow for the geometry tests: a camera over a flat ground plane, moving and
// rotating at known rates, with ground points projected at two instants by OpenCV's own
// cv::projectPoints (distortion included). Nothing here uses evalt's geometry code, so a sign
// or frame error there cannot cancel out against the same error here.

#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "evalt/core/samples.hpp"
#include "evalt/flow/flow_field.hpp"

namespace evalt::test {

struct ExactFlight {
  // Scene
  double altitude_m = 20;  // camera height above the ground at the mid-time
  double airspeed = 15;    // m/s along body x at the mid-time
  // The camera's velocity in the body frame when not along the nose (a crab, an angle of attack).
  std::optional<Eigen::Vector3d> velocity_body;
  double roll = 0, pitch = 0, yaw = 0.3;  // body attitude at the mid-time, rad
  double tilt_rad = 45 * std::numbers::pi / 180;
  Eigen::Vector3d w_cam = Eigen::Vector3d::Zero();  // camera angular rate, camera frame, rad/s
  // Camera
  cv::Size size{640, 480};
  double fx = 400, fy = 410, cx = 322, cy = 236;
  std::array<double, 5> dist{};
  Eigen::Matrix3d R_cam_imu = Eigen::Matrix3d::Identity();
  // Timing
  std::int64_t t_from = 1'000'000, t_to = 1'010'000;
};

// Frames written out again independently of evalt/geometry/frames.hpp, from the pipeline digest.
inline Eigen::Matrix3d cam_to_body(double phi) {
  Eigen::Matrix3d T;
  T << 0, -std::sin(phi), std::cos(phi), 1, 0, 0, 0, std::cos(phi), std::sin(phi);
  return T;
}
inline Eigen::Matrix3d body_to_world(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

struct ExactFlow {
  FlowField flow;                      // every vector tracked
  std::vector<ImuSample> imu;          // 800 Hz, covering the interval
  std::vector<double> depression_rad;  // of each feature's ray at the mid-time
};

/// Camera pose at time t: (camera-to-world rotation, position in NED with ground at z = 0).
inline std::pair<Eigen::Matrix3d, Eigen::Vector3d> pose(const ExactFlight& f, std::int64_t t) {
  const double t_mid = 0.5 * static_cast<double>(f.t_from + f.t_to);
  const double tau = (static_cast<double>(t) - t_mid) * 1e-6;
  const Eigen::Matrix3d C_mid = body_to_world(f.roll, f.pitch, f.yaw) * cam_to_body(f.tilt_rad);
  const Eigen::Matrix3d C =
      C_mid *
      Eigen::AngleAxisd(f.w_cam.norm() * tau, f.w_cam.norm() > 0 ? f.w_cam.normalized() : Eigen::Vector3d::UnitX())
          .toRotationMatrix();
  const Eigen::Vector3d v_world =
      body_to_world(f.roll, f.pitch, f.yaw) * f.velocity_body.value_or(Eigen::Vector3d(f.airspeed, 0, 0));
  const Eigen::Vector3d position = Eigen::Vector3d(0, 0, -f.altitude_m) + v_world * tau;
  return {C, position};
}

inline cv::Point2d project(const ExactFlight& f, const Eigen::Matrix3d& C, const Eigen::Vector3d& c,
                           const Eigen::Vector3d& X) {
  const Eigen::Matrix3d R = C.transpose();  // world to camera
  const Eigen::Vector3d t = -R * c;
  cv::Mat Rm, rvec, tvec;
  cv::eigen2cv(R, Rm);
  cv::Rodrigues(Rm, rvec);
  cv::eigen2cv(t, tvec);
  const cv::Matx33d K(f.fx, 0, f.cx, 0, f.fy, f.cy, 0, 0, 1);
  std::vector<cv::Point3d> object{{X.x(), X.y(), X.z()}};
  std::vector<cv::Point2d> image;
  cv::projectPoints(object, rvec, tvec, K, cv::Mat(f.dist), image);
  return image[0];
}

/// Ground points seen at both instants, sampled on a grid of rays at the mid-time, with
/// optional Gaussian pixel noise on the end points.
inline ExactFlow make_exact_flow(const ExactFlight& f, double noise_px = 0, unsigned seed = 1) {
  ExactFlow out;
  out.flow.t_from = f.t_from;
  out.flow.t_to = f.t_to;
  const std::int64_t t_mid = (f.t_from + f.t_to) / 2;
  const auto [C_mid, c_mid] = pose(f, t_mid);
  const auto [C0, c0] = pose(f, f.t_from);
  const auto [C1, c1] = pose(f, f.t_to);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, noise_px);
  for (int gy = 1; gy < 12; ++gy) {
    for (int gx = 1; gx < 16; ++gx) {
      // A ray at the mid-time through a grid pixel (pinhole, ignoring distortion: the ray only
      // chooses which ground point to use).
      const Eigen::Vector3d ray_cam((f.size.width * gx / 16.0 - f.cx) / f.fx, (f.size.height * gy / 12.0 - f.cy) / f.fy,
                                    1);
      const Eigen::Vector3d ray = C_mid * ray_cam.normalized();
      if (ray.z() < 0.05) continue;  // at or above the horizon
      const Eigen::Vector3d X = c_mid + ray * (-c_mid.z() / ray.z());
      const Eigen::Vector3d X0 = C0.transpose() * (X - c0), X1 = C1.transpose() * (X - c1);
      if (X0.z() < 0.1 || X1.z() < 0.1) continue;
      const cv::Point2d p0 = project(f, C0, c0, X), p1 = project(f, C1, c1, X);
      const auto inside = [&](cv::Point2d p) {
        return p.x > 1 && p.y > 1 && p.x < f.size.width - 2 && p.y < f.size.height - 2;
      };
      if (!inside(p0) || !inside(p1)) continue;
      FlowVector v;
      v.start = cv::Point2f(static_cast<float>(p0.x), static_cast<float>(p0.y));
      v.end = cv::Point2f(static_cast<float>(p1.x + noise(rng)), static_cast<float>(p1.y + noise(rng)));
      v.tracked = true;
      out.flow.vectors.push_back(v);
      out.depression_rad.push_back(std::asin(ray.z()));
    }
  }
  const Eigen::Vector3d w_imu = f.R_cam_imu.transpose() * f.w_cam;
  for (std::int64_t t = f.t_from - 5000; t <= f.t_to + 5000; t += 1250) {
    out.imu.push_back({t, w_imu.x(), w_imu.y(), w_imu.z(), 0, 0, -9.81});
  }
  return out;
}

}  // namespace evalt::test
