#include "evalt/geometry/camera_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include <Eigen/LU>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

/// Distorts normalised coordinates (OpenCV's model).
cv::Point2d distort(const std::array<double, 5>& k, double x, double y) {
  const double r2 = x * x + y * y;
  const double radial = 1 + k[0] * r2 + k[1] * r2 * r2 + k[4] * r2 * r2 * r2;
  return {x * radial + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x),
          y * radial + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y};
}

/// The equidistant model's distorted angle theta_d of the angle theta.
double equidistant(const std::array<double, 5>& k, double theta) {
  const double t2 = theta * theta;
  return theta * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
}

/// Distorts normalised coordinates with `model`.
cv::Point2d distort(DistortionModel model, const std::array<double, 5>& k, double x, double y) {
  if (model == DistortionModel::radtan) return distort(k, x, y);
  const double r = std::hypot(x, y);
  if (r < 1e-15) return {x, y};
  const double s = equidistant(k, std::atan(r)) / r;
  return {x * s, y * s};
}

std::string text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

bool CameraModel::has_distortion() const noexcept {
  // The fisheye model projects by the ray's angle even with no coefficient (r_d = theta):
  // taking it for a pinhole then would be wrong on every pixel off the axis.
  if (distortion_model == DistortionModel::equidistant) return true;
  for (const double k : distortion) {
    if (k != 0) return true;
  }
  return false;
}

Eigen::Vector3d CameraModel::ray(cv::Point2d pixel) const {
  const double xd = (pixel.x - cx) / fx, yd = (pixel.y - cy) / fy;
  if (!has_distortion()) return {xd, yd, 1.0};
  if (distortion_model == DistortionModel::equidistant) {
    // Newton on theta_d(theta) = |x_d|, from theta = theta_d.
    const double rd = std::hypot(xd, yd);
    if (rd < 1e-15) return {xd, yd, 1.0};
    double theta = std::min(rd, 1.5);
    for (int i = 0; i < 50; ++i) {
      const double t2 = theta * theta;
      const auto& k = distortion;
      const double f = equidistant(k, theta) - rd;
      const double df = 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
      const double step = f / df;
      theta = std::clamp(theta - step, 0.0, 1.5707963);
      if (std::abs(step) < 1e-12) break;
    }
    if (!(std::abs(equidistant(distortion, theta) - rd) < 1e-9)) {
      // Beyond 90 degrees, or past a fold of theta_d(theta): no ray with z = 1.
      const double nan = std::numeric_limits<double>::quiet_NaN();
      return {nan, nan, 1.0};
    }
    const double s = std::tan(theta) / rd;
    return {xd * s, yd * s, 1.0};
  }
  // Fixed-point iteration x = (x_d - tangential(x)) / radial(x), as OpenCV does, run until
  // converged rather than for a fixed five steps.
  double x = xd, y = yd;
  for (int i = 0; i < 50; ++i) {
    const cv::Point2d d = distort(distortion, x, y);
    const double ex = d.x - xd, ey = d.y - yd;
    if (ex * ex + ey * ey < 1e-20) return {x, y, 1.0};
    const double r2 = x * x + y * y;
    const double radial = 1 + distortion[0] * r2 + distortion[1] * r2 * r2 + distortion[4] * r2 * r2 * r2;
    const double tx = 2 * distortion[2] * x * y + distortion[3] * (r2 + 2 * x * x);
    const double ty = distortion[2] * (r2 + 2 * y * y) + 2 * distortion[3] * x * y;
    x = (xd - tx) / radial;
    y = (yd - ty) / radial;
  }
  // The fixed point stops contracting near a fold of strong barrel distortion (k1 below about
  // -0.18 on a 72 degree lens), and runs away past one. Newton's method converges wherever a
  // ray exists: from the distorted point, inside the fold, each step halved until it reduces
  // the error.
  const auto& k = distortion;
  const auto residual = [&](double u, double v) {
    const cv::Point2d d = distort(k, u, v);
    return cv::Point2d(d.x - xd, d.y - yd);
  };
  x = xd, y = yd;
  cv::Point2d e = residual(x, y);
  for (int i = 0; i < 100; ++i) {
    const double err = e.x * e.x + e.y * e.y;
    if (err < 1e-20) return {x, y, 1.0};
    const double r2 = x * x + y * y;
    const double radial = 1 + k[0] * r2 + k[1] * r2 * r2 + k[4] * r2 * r2 * r2;
    const double radial_dr2 = k[0] + 2 * k[1] * r2 + 3 * k[4] * r2 * r2;
    const double j00 = radial + 2 * x * x * radial_dr2 + 2 * k[2] * y + 6 * k[3] * x;
    const double j01 = 2 * x * y * radial_dr2 + 2 * k[2] * x + 2 * k[3] * y;
    const double j10 = 2 * x * y * radial_dr2 + 2 * k[2] * x + 2 * k[3] * y;
    const double j11 = radial + 2 * y * y * radial_dr2 + 6 * k[2] * y + 2 * k[3] * x;
    const double det = j00 * j11 - j01 * j10;
    if (!(det > 0)) break;  // at or past the fold: no ray found from here
    double sx = (j11 * e.x - j01 * e.y) / det, sy = (j00 * e.y - j10 * e.x) / det;
    bool reduced = false;
    for (int h = 0; h < 30 && !reduced; ++h, sx *= 0.5, sy *= 0.5) {
      const cv::Point2d trial = residual(x - sx, y - sy);
      if (trial.x * trial.x + trial.y * trial.y < err) {
        x -= sx, y -= sy, e = trial;
        reduced = true;
      }
    }
    if (!reduced) break;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {nan, nan, 1.0};
}

cv::Point2d CameraModel::project(const Eigen::Vector3d& d) const {
  const double x = d.x() / d.z(), y = d.y() / d.z();
  const cv::Point2d n = has_distortion() ? distort(distortion_model, distortion, x, y) : cv::Point2d(x, y);
  return {fx * n.x + cx, fy * n.y + cy};
}

void CameraModel::validate() const {
  const auto fail = [](const std::string& what) { throw ConfigError("camera: " + what); };
  if (resolution.width < 1 || resolution.height < 1 || resolution.width > 65535 || resolution.height > 65535) {
    fail("width and height must be 1..65535, got " + std::to_string(resolution.width) + "x" +
         std::to_string(resolution.height));
  }
  if (!(fx > 0 && fx < 1e5)) fail("fx must be in (0, 1e5) pixels, got " + text(fx));
  if (!(fy > 0 && fy < 1e5)) fail("fy must be in (0, 1e5) pixels, got " + text(fy));
  if (!(cx >= 0 && cx <= resolution.width)) fail("cx must lie in [0, width], got " + text(cx));
  if (!(cy >= 0 && cy <= resolution.height)) fail("cy must lie in [0, height], got " + text(cy));
  for (const double k : distortion) {
    if (!(std::abs(k) < 100)) fail("distortion coefficients must be finite and below 100, got " + text(k));
  }
  if (distortion_model == DistortionModel::equidistant && distortion[4] != 0) {
    fail("the equidistant model has four coefficients k1..k4: the fifth must be 0");
  }
  if (has_distortion()) {
    // Every pixel must have a ray. The distorted radius is largest on the image's border, so
    // where the border's pixels come back through project(ray(p)) the inside does too; a
    // distortion that folds back first (strong barrel) leaves the corners without one. The
    // four corners always, and the rest of the border at most 4096 pixels.
    const int w = resolution.width, h = resolution.height;
    const auto coefficients = [&] {
      return text(distortion[0]) + " " + text(distortion[1]) + " " + text(distortion[2]) + " " + text(distortion[3]) +
             " " + text(distortion[4]);
    };
    double max_radius = 0;  // of the border's rays, in the undistorted normalised plane (or angle)
    const auto check = [&](cv::Point2d p) {
      const Eigen::Vector3d a = ray(p);
      const cv::Point2d back = project(a);
      if (!(std::hypot(back.x - p.x, back.y - p.y) < 1e-3)) {
        fail("the distortion folds back inside the image: no ray reaches pixel (" + text(p.x) + ", " + text(p.y) +
             "); distortion " + coefficients());
      }
      const double r = std::hypot(a.x(), a.y());
      max_radius = std::max(max_radius, distortion_model == DistortionModel::equidistant ? std::atan(r) : r);
    };
    for (const cv::Point2d corner :
         {cv::Point2d(0, 0), cv::Point2d(w - 1.0, 0), cv::Point2d(0, h - 1.0), cv::Point2d(w - 1.0, h - 1.0)}) {
      check(corner);
    }
    const long long perimeter = 2LL * (w + h);
    const long long stride = std::max(1LL, perimeter / 4096);
    for (long long i = 0; i < perimeter; i += stride) {
      if (i < w) {
        check({static_cast<double>(i), 0.0});
      } else if (i < 2LL * w) {
        check({static_cast<double>(i - w), h - 1.0});
      } else if (i < 2LL * w + h) {
        check({0.0, static_cast<double>(i - 2LL * w)});
      } else {
        check({w - 1.0, static_cast<double>(i - 2LL * w - h)});
      }
    }
    // A fold with a second rising branch beyond it gives the border rays, on that branch, and
    // maps pixels inside twice: the radial map must rise all the way out to the border's rays.
    const auto& k = distortion;
    for (int i = 1; i <= 256; ++i) {
      const double r = max_radius * i / 256, r2 = r * r;
      const double slope = distortion_model == DistortionModel::equidistant
                               ? 1 + r2 * (3 * k[0] + r2 * (5 * k[1] + r2 * (7 * k[2] + r2 * 9 * k[3])))
                               : 1 + r2 * (3 * k[0] + r2 * (5 * k[1] + r2 * 7 * k[4]));
      if (!(slope > 0)) {
        fail("the distortion folds back inside the image: its radial map turns at " + text(r) +
             (distortion_model == DistortionModel::equidistant ? " rad" : " (normalised)") +
             ", inside the border's rays; distortion " + coefficients());
      }
    }
  }
  if (!(tilt_deg >= -90 && tilt_deg <= 90)) fail("tilt_deg must be -90..90, got " + text(tilt_deg));
  if (!(focal_length_sigma >= 0 && focal_length_sigma <= 0.5)) {
    fail("focal_length_sigma must be 0..0.5, got " + text(focal_length_sigma));
  }
  if (!(tilt_sigma_deg >= 0 && tilt_sigma_deg <= 30)) fail("tilt_sigma_deg must be 0..30, got " + text(tilt_sigma_deg));
  const double orthogonality = (R_cam_imu.transpose() * R_cam_imu - Eigen::Matrix3d::Identity()).norm();
  if (!(orthogonality < 1e-3) || !(std::abs(R_cam_imu.determinant() - 1) < 1e-3)) {
    fail("R_cam_imu must be a rotation matrix (orthonormal, determinant +1)");
  }
  if (!(t_cam_imu.allFinite() && t_cam_imu.norm() < 100)) fail("t_cam_imu must be finite and under 100 m");
}

}  // namespace evalt
