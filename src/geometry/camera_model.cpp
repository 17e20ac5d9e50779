#include "evalt/geometry/camera_model.hpp"

#include <cmath>
#include <string>

#include <Eigen/LU>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "io/yaml_file.hpp"

namespace evalt {
namespace {

/// Distorts normalised coordinates (OpenCV's model).
cv::Point2d distort(const std::array<double, 5>& k, double x, double y) {
  const double r2 = x * x + y * y;
  const double radial = 1 + k[0] * r2 + k[1] * r2 * r2 + k[4] * r2 * r2 * r2;
  return {x * radial + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x),
          y * radial + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y};
}

std::string text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

bool CameraModel::has_distortion() const noexcept {
  for (const double k : distortion) {
    if (k != 0) return true;
  }
  return false;
}

Eigen::Vector3d CameraModel::ray(cv::Point2d pixel) const {
  const double xd = (pixel.x - cx) / fx, yd = (pixel.y - cy) / fy;
  if (!has_distortion()) return {xd, yd, 1.0};
  // Fixed-point iteration x = (x_d - tangential(x)) / radial(x), as OpenCV does, run until
  // converged rather than for a fixed five steps.
  double x = xd, y = yd;
  for (int i = 0; i < 50; ++i) {
    const cv::Point2d d = distort(distortion, x, y);
    const double ex = d.x - xd, ey = d.y - yd;
    if (ex * ex + ey * ey < 1e-20) break;
    const double r2 = x * x + y * y;
    const double radial = 1 + distortion[0] * r2 + distortion[1] * r2 * r2 + distortion[4] * r2 * r2 * r2;
    const double tx = 2 * distortion[2] * x * y + distortion[3] * (r2 + 2 * x * x);
    const double ty = distortion[2] * (r2 + 2 * y * y) + 2 * distortion[3] * x * y;
    x = (xd - tx) / radial;
    y = (yd - ty) / radial;
  }
  return {x, y, 1.0};
}

cv::Point2d CameraModel::project(const Eigen::Vector3d& d) const {
  const double x = d.x() / d.z(), y = d.y() / d.z();
  const cv::Point2d n = has_distortion() ? distort(distortion, x, y) : cv::Point2d(x, y);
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
  if (!(tilt_deg >= -90 && tilt_deg <= 90)) fail("tilt_deg must be -90..90, got " + text(tilt_deg));
  const double orthogonality = (R_cam_imu.transpose() * R_cam_imu - Eigen::Matrix3d::Identity()).norm();
  if (!(orthogonality < 1e-3) || !(std::abs(R_cam_imu.determinant() - 1) < 1e-3)) {
    fail("R_cam_imu must be a rotation matrix (orthonormal, determinant +1)");
  }
}

CameraModel read_camera_yaml(const std::filesystem::path& path) {
  const std::string name = path.string();
  cv::FileStorage fs = io_detail::open_yaml(path, "camera file");
  CameraModel cam;
  const auto node = [&](const char* key) {
    const cv::FileNode n = fs[key];
    if (n.empty() || n.isNone()) throw InputError(name, std::string("missing key '") + key + "'");
    return n;
  };
  const auto real = [&](const char* key) {
    const cv::FileNode n = node(key);
    if (!n.isReal() && !n.isInt()) throw InputError(name, std::string("key '") + key + "' must be a number");
    return static_cast<double>(n);
  };
  const auto integer = [&](const char* key) {
    const cv::FileNode n = node(key);
    if (!n.isInt()) throw InputError(name, std::string("key '") + key + "' must be an integer");
    return static_cast<int>(n);
  };
  try {
    cam.resolution = {integer("width"), integer("height")};
    cam.fx = real("fx");
    cam.fy = real("fy");
    cam.cx = real("cx");
    cam.cy = real("cy");
    cam.tilt_deg = real("tilt_deg");
    const cv::FileNode dist = node("dist");
    if (!dist.isSeq() || dist.size() != 5) throw InputError(name, "key 'dist' must be a sequence of 5 numbers (k1 k2 p1 p2 k3)");
    for (int i = 0; i < 5; ++i) {
      const cv::FileNode k = dist[i];
      if (!k.isReal() && !k.isInt()) throw InputError(name, "key 'dist' must be a sequence of 5 numbers");
      cam.distortion[static_cast<std::size_t>(i)] = static_cast<double>(k);
    }
    const cv::FileNode r = fs["R_cam_imu"];
    if (!r.empty() && !r.isNone()) {
      cv::Mat R;
      r >> R;
      if (R.rows != 3 || R.cols != 3) throw InputError(name, "key 'R_cam_imu' must be a 3x3 matrix");
      R.convertTo(R, CV_64F);
      cv::cv2eigen(R, cam.R_cam_imu);
    }
  } catch (const cv::Exception& e) {
    throw InputError(name, "malformed value: " + std::string(e.err));
  }
  try {
    cam.validate();
  } catch (const ConfigError& e) {
    throw InputError(name, e.what());
  }
  return cam;
}

void write_camera_yaml(const std::filesystem::path& path, const CameraModel& camera) {
  camera.validate();
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "width" << camera.resolution.width << "height" << camera.resolution.height;
  fs << "fx" << camera.fx << "fy" << camera.fy << "cx" << camera.cx << "cy" << camera.cy;
  fs << "dist" << "[:";
  for (const double k : camera.distortion) fs << k;
  fs << "]";
  fs << "tilt_deg" << camera.tilt_deg;
  cv::Mat R;
  cv::eigen2cv(camera.R_cam_imu, R);
  fs << "R_cam_imu" << R;
  AtomicOutputFile file(path);
  file.write(fs.releaseAndGetString());
  file.commit();
}

}  // namespace evalt
