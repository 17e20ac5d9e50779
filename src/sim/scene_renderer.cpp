// The renderer's double-precision shading: buildings, their rates, depth_at, and the choice
// between it and the vector kernel over flat ground (render_kernel.cpp).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "evalt/sim/scene.hpp"
#include "sim/ground_texture_sampling.hpp"

namespace evalt::sim {

SceneRenderer::SceneRenderer(const CameraModel& camera, const GroundTexture& texture, std::vector<Building> buildings)
    : camera_(camera), texture_(texture), buildings_(std::move(buildings)) {
  camera_.validate();
  const cv::Size size = camera_.resolution;
  rays_.resize(3 * static_cast<std::size_t>(size.area()));
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const Eigen::Vector3f r = camera_.direction({x + 0.0, y + 0.0}).cast<float>();
      std::copy_n(r.data(), 3, &rays_[3 * static_cast<std::size_t>(y * size.width + x)]);
    }
  }
  pixel_angle_ = 1.0 / std::sqrt(camera_.fx * camera_.fy);
}

EVALT_HOT_INLINE SceneRenderer::Hit SceneRenderer::shade(const Eigen::Vector3d& p, const Eigen::Vector3d& d,
                                                         bool gradient) const {
  Hit hit;
  if (!p.allFinite() || !d.allFinite()) return hit;  // the sky, as the kernel has it
  const double t_ground = d.z() > 1e-9 ? -p.z() / d.z() : std::numeric_limits<double>::infinity();
  if (t_ground >= 0 && t_ground < max_distance_m) {  // ahead (a camera below the ground sees sky)
    const double x = p.x() + t_ground * d.x(), y = p.y() + t_ground * d.y();
    // The footprint of a pixel: its angular size at that distance, stretched by the slant.
    const double footprint = t_ground * pixel_angle_ / std::sqrt(std::max(d.z(), 0.02));
    hit.intensity = texture_.sample(x, y, footprint, gradient ? hit.gradient : nullptr);
    hit.distance = t_ground;
    hit.what = Hit::ground;
  }
  for (const Building& b : buildings_) {
    // Slab test against the box [north] x [east] x [-height, 0].
    double t0 = 0, t1 = std::min(hit.distance, max_distance_m);
    const double lo[3] = {b.north_min, b.east_min, -b.height}, hi[3] = {b.north_max, b.east_max, 0};
    int axis = -1;
    bool miss = false;
    for (int k = 0; k < 3 && !miss; ++k) {
      if (std::abs(d[k]) < 1e-12) {
        if (p[k] < lo[k] || p[k] > hi[k]) miss = true;
        continue;
      }
      double a = (lo[k] - p[k]) / d[k], c = (hi[k] - p[k]) / d[k];
      if (a > c) std::swap(a, c);
      if (a > t0) {
        t0 = a;
        axis = k;
      }
      t1 = std::min(t1, c);
      if (t0 > t1) miss = true;
    }
    if (miss || axis < 0 || t0 >= hit.distance) continue;
    const Eigen::Vector3d at = p + t0 * d;
    // Walls show the detail texture in (along-wall, height) coordinates, the roof in (n, e).
    const double footprint = t0 * pixel_angle_ / std::sqrt(std::max(std::abs(d[axis]), 0.02));
    const double s = axis == 0 ? at.y() : at.x();
    const double r = axis == 2 ? at.y() : at.z();
    hit.intensity = b.brightness * texture_.sample(axis == 2 ? at.x() : s, r + 1000.0, footprint);
    hit.distance = t0;
    hit.what = Hit::building;
  }
  return hit;
}

/// ln x for the positive normal floats that shading gives, from fast_log2.
inline float fast_log(float x) { return static_cast<float>(std::numbers::ln2 * detail::fast_log2(x)); }

float SceneRenderer::render_pixel(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position, int x,
                                  int y) const {
  if (buildings_.empty()) return render_ground(R_world_cam, position, nullptr, cv::Range(), cv::Point(x, y));
  const Eigen::Matrix3f R = R_world_cam.cast<float>();
  const Eigen::Vector3d d = (R * ray(x, y)).cast<double>();
  return fast_log(shade(position, d, false).intensity + 1e-3f);
}

void SceneRenderer::render(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position,
                           cv::Mat& log_image) const {
  log_image.create(camera_.resolution, CV_32F);
  render_rows(R_world_cam, position, log_image, cv::Range(0, camera_.resolution.height));
}

void SceneRenderer::render_rows(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position, cv::Mat& log_image,
                                cv::Range rows) const {
  const cv::Size size = camera_.resolution;
  CV_Assert(log_image.type() == CV_32F && log_image.size() == size && rows.start >= 0 && rows.end <= size.height);
  render_rows(R_world_cam, position, nullptr, log_image, nullptr, rows);
}

void SceneRenderer::render_rows(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position,
                                const CameraMotion& motion, cv::Mat& log_image, cv::Mat& log_rate,
                                cv::Range rows) const {
  const cv::Size size = camera_.resolution;
  CV_Assert(log_image.type() == CV_32F && log_image.size() == size && log_rate.type() == CV_32F &&
            log_rate.size() == size && rows.start >= 0 && rows.end <= size.height);
  render_rows(R_world_cam, position, &motion, log_image, &log_rate, rows);
}

void SceneRenderer::render(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position,
                           const CameraMotion& motion, cv::Mat& log_image, cv::Mat& log_rate) const {
  log_image.create(camera_.resolution, CV_32F);
  log_rate.create(camera_.resolution, CV_32F);
  render_rows(R_world_cam, position, &motion, log_image, &log_rate, cv::Range(0, camera_.resolution.height));
}

void SceneRenderer::render_rows(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position,
                                const CameraMotion* motion, cv::Mat& log_image, cv::Mat* log_rate,
                                cv::Range rows) const {
  const cv::Size size = camera_.resolution;
  const Eigen::Matrix3f R = R_world_cam.cast<float>();
  // Over flat ground the image and its rate are the kernel's.
  if (buildings_.empty()) {
    render_ground(R_world_cam, position, &log_image, rows, cv::Point(), motion, log_rate);
    return;
  }
  cv::parallel_for_(rows, [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      float* out = log_image.ptr<float>(y);
      float* rate = log_rate ? log_rate->ptr<float>(y) : nullptr;
      for (int x = 0; x < size.width; ++x) {
        const Eigen::Vector3d d = (R * ray(x, y)).cast<double>();
        const Hit hit = shade(position, d, rate != nullptr);
        const float intensity = hit.intensity + 1e-3f;
        out[x] = fast_log(intensity);
        if (!rate) continue;
        if (hit.what == Hit::sky) {
          rate[x] = 0;  // uniform
        } else if (hit.what == Hit::building) {
          rate[x] = std::numeric_limits<float>::quiet_NaN();  // not modelled: interpolate linearly
        } else {
          // The ground point X = p + t d that the pixel sees moves as the camera does: with
          // d' = w x d and t = -p_z / d_z, t' = (-v_z - t d'_z) / d_z and X' = v + t' d + t d'.
          const Eigen::Vector3d d_dot = motion->angular_velocity.cross(d);
          const double t = hit.distance, t_dot = (-motion->velocity.z() - t * d_dot.z()) / d.z();
          const double x_dot = motion->velocity.x() + t_dot * d.x() + t * d_dot.x();
          const double y_dot = motion->velocity.y() + t_dot * d.y() + t * d_dot.y();
          // The footprint t angle / sqrt(d_z) drifts too, and with it the level of detail.
          const double octaves_dot =
              t > 0 ? (t_dot / t - (d.z() > 0.02 ? 0.5 * d_dot.z() / d.z() : 0.0)) / std::numbers::ln2 : 0.0;
          // d ln(I + eps) / dt
          rate[x] = static_cast<float>(
              (hit.gradient[0] * x_dot + hit.gradient[1] * y_dot + hit.gradient[2] * octaves_dot) / intensity);
        }
      }
    }
  });
}

double SceneRenderer::depth_at(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position, double u,
                               double v) const {
  const cv::Size size = camera_.resolution;
  const int x = std::clamp(static_cast<int>(u * (size.width - 1)), 0, size.width - 1);
  const int y = std::clamp(static_cast<int>(v * (size.height - 1)), 0, size.height - 1);
  const Eigen::Vector3d d = R_world_cam * ray(x, y).cast<double>();
  return shade(position, d, false).distance;
}

}  // namespace evalt::sim
