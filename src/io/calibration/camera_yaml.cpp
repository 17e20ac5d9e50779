#include "evalt/io/calibration/camera_yaml.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/io/text/yaml_reader.hpp"

namespace evalt {

namespace {

/// Kalibr's camchain: the first camera's block `cam0` (pinhole, radtan or equidistant).
/// Kalibr's other keys (`cam_overlaps`, `rostopic`, further cameras) are not ours to check.
CameraModel read_kalibr_camchain(const YamlReader& yaml, std::optional<double> tilt_deg) {
  CameraModel cam;
  std::string model;
  yaml.read_text("cam0.camera_model", model);
  if (model != "pinhole") yaml.fail("cam0.camera_model", "must be 'pinhole' (the only model evalt projects with)");
  const auto intrinsics = yaml.read_numbers("cam0.intrinsics", 4, "fu fv pu pv");
  if (!intrinsics) yaml.fail("missing key 'cam0.intrinsics'");
  cam.fx = (*intrinsics)[0];
  cam.fy = (*intrinsics)[1];
  cam.cx = (*intrinsics)[2];
  cam.cy = (*intrinsics)[3];
  const auto resolution = yaml.read_numbers("cam0.resolution", 2, "width height");
  if (!resolution) yaml.fail("missing key 'cam0.resolution'");
  for (const double v : *resolution) {
    if (v != std::floor(v) || !(v >= 1 && v <= 65535)) yaml.fail("cam0.resolution", "must hold two integers 1..65535");
  }
  cam.resolution = {static_cast<int>((*resolution)[0]), static_cast<int>((*resolution)[1])};
  std::string distortion = "none";
  if (!yaml.has("cam0.distortion_model") && yaml.has("cam0.distortion_coeffs")) {
    yaml.fail(
        "missing key 'cam0.distortion_model': cam0.distortion_coeffs mean nothing without their model "
        "(radtan, equidistant or none)");
  }
  yaml.read_text("cam0.distortion_model", distortion);
  if (distortion == "none" && yaml.has("cam0.distortion_coeffs")) {
    const auto k = yaml.read_numbers("cam0.distortion_coeffs", 4, "k1 k2 r1 r2");
    if (std::any_of(k->begin(), k->end(), [](double v) { return v != 0; })) {
      yaml.fail("cam0.distortion_coeffs", "must be zero with distortion_model 'none' (they would be ignored)");
    }
  }
  if (distortion == "radtan" || distortion == "equidistant") {
    const auto k =
        yaml.read_numbers("cam0.distortion_coeffs", 4, distortion == "radtan" ? "k1 k2 r1 r2" : "k1 k2 k3 k4");
    if (!k) yaml.fail("missing key 'cam0.distortion_coeffs'");
    std::copy(k->begin(), k->end(), cam.distortion.begin());
    if (distortion == "equidistant") cam.distortion_model = DistortionModel::equidistant;
  } else if (distortion != "none") {
    yaml.fail("cam0.distortion_model", "must be radtan, equidistant or none, not '" + distortion + "'");
  }
  if (const auto T = yaml.read_matrix("cam0.T_cam_imu", 4, 4)) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) cam.R_cam_imu(r, c) = (*T)[static_cast<std::size_t>(4 * r + c)];
      cam.t_cam_imu[r] = (*T)[static_cast<std::size_t>(4 * r + 3)];
    }
    if ((*T)[12] != 0 || (*T)[13] != 0 || (*T)[14] != 0 || (*T)[15] != 1) {
      yaml.fail("cam0.T_cam_imu", "must be a homogeneous transform (last row 0 0 0 1)");
    }
  }
  if (yaml.has("cam0.timeshift_cam_imu")) {
    const double shift_s = yaml.required_number("cam0.timeshift_cam_imu");
    if (!(std::abs(shift_s) < 1e3)) yaml.fail("cam0.timeshift_cam_imu", "must be under 1000 s");
    cam.imu_time_shift_us = std::llround(shift_s * 1e6);
  }
  if (tilt_deg) {
    cam.tilt_deg = *tilt_deg;
  } else if (yaml.has("cam0.tilt_deg")) {
    cam.tilt_deg = yaml.required_number("cam0.tilt_deg");
  } else {
    yaml.fail(
        "missing key 'cam0.tilt_deg': Kalibr does not calibrate the camera's downward tilt to the body, in "
        "degrees; add it to cam0 or give it (--tilt-deg)");
  }
  yaml.read("cam0.focal_length_sigma", cam.focal_length_sigma);
  yaml.read("cam0.tilt_sigma_deg", cam.tilt_sigma_deg);
  return cam;
}

/// The file's key behind each value `CameraModel::validate` names (its messages read
/// "camera: fx must be ..."; those about the distortion's shape start "the").
struct CameraKey {
  std::string_view field, plain, kalibr;
};
constexpr CameraKey camera_keys[] = {
    {"width", "width", "cam0.resolution"},
    {"fx", "fx", "cam0.intrinsics"},
    {"fy", "fy", "cam0.intrinsics"},
    {"cx", "cx", "cam0.intrinsics"},
    {"cy", "cy", "cam0.intrinsics"},
    {"distortion", "dist", "cam0.distortion_coeffs"},
    {"the", "dist", "cam0.distortion_coeffs"},
    {"tilt_deg", "tilt_deg", "cam0.tilt_deg"},
    {"R_cam_imu", "R_cam_imu", "cam0.T_cam_imu"},
    {"focal_length_sigma", "focal_length_sigma", "cam0.focal_length_sigma"},
    {"tilt_sigma_deg", "tilt_sigma_deg", "cam0.tilt_sigma_deg"},
};

/// A range error of the camera at the line and column of the key it names, when the file
/// has that key; else for the file.
[[noreturn]] void fail_at_named_key(const YamlReader& yaml, const std::string& message, bool kalibr) {
  constexpr std::string_view prefix = "camera: ";
  if (message.starts_with(prefix)) {
    const std::string_view rest = std::string_view(message).substr(prefix.size());
    const std::string_view field = rest.substr(0, rest.find(' '));
    for (const CameraKey& k : camera_keys) {
      const std::string key(kalibr ? k.kalibr : k.plain);
      if (k.field == field && yaml.has(key)) yaml.fail_at(key, message);
    }
  }
  yaml.fail(message);
}

}  // namespace

CameraModel read_camera_yaml(const std::filesystem::path& path, std::optional<double> tilt_deg) {
  const YamlReader yaml(path, "camera file");
  CameraModel cam;
  if (yaml.has("cam0")) {
    cam = read_kalibr_camchain(yaml, tilt_deg);
  } else {
    cam.resolution = {yaml.required_integer("width"), yaml.required_integer("height")};
    cam.fx = yaml.required_number("fx");
    cam.fy = yaml.required_number("fy");
    cam.cx = yaml.required_number("cx");
    cam.cy = yaml.required_number("cy");
    cam.tilt_deg = tilt_deg ? *tilt_deg : yaml.required_number("tilt_deg");
    if (tilt_deg) (void)yaml.has("tilt_deg");  // overridden, not unknown
    std::string model = "radtan";
    yaml.read_text("distortion_model", model);
    if (model != "radtan" && model != "equidistant") {
      yaml.fail("distortion_model", "must be radtan or equidistant, not '" + model + "'");
    }
    const bool equidistant = model == "equidistant";
    cam.distortion_model = equidistant ? DistortionModel::equidistant : DistortionModel::radtan;
    const auto dist = yaml.read_numbers("dist", equidistant ? 4 : 5, equidistant ? "k1 k2 k3 k4" : "k1 k2 p1 p2 k3");
    if (!dist) yaml.fail("missing key 'dist'");
    std::copy(dist->begin(), dist->end(), cam.distortion.begin());
    if (const auto R = yaml.read_matrix("R_cam_imu", 3, 3)) {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) cam.R_cam_imu(r, c) = (*R)[static_cast<std::size_t>(3 * r + c)];
      }
    }
    if (const auto t = yaml.read_numbers("t_cam_imu", 3, "x y z, m")) cam.t_cam_imu = Eigen::Vector3d(t->data());
    yaml.read("focal_length_sigma", cam.focal_length_sigma);
    yaml.read("tilt_sigma_deg", cam.tilt_sigma_deg);
    int shift = 0;
    yaml.read("imu_time_shift_us", shift);
    cam.imu_time_shift_us = shift;
    yaml.reject_unknown_keys();
  }
  try {
    cam.validate();
  } catch (const ConfigError& e) {
    fail_at_named_key(yaml, e.what(), yaml.has("cam0"));
  }
  return cam;
}

void write_camera_yaml(const std::filesystem::path& path, const CameraModel& camera) {
  camera.validate();
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "width" << camera.resolution.width << "height" << camera.resolution.height;
  fs << "fx" << camera.fx << "fy" << camera.fy << "cx" << camera.cx << "cy" << camera.cy;
  const bool equidistant = camera.distortion_model == DistortionModel::equidistant;
  if (equidistant)
    fs << "distortion_model"
       << "equidistant";
  fs << "dist"
     << "[:";
  for (std::size_t i = 0; i < (equidistant ? 4u : 5u); ++i) fs << camera.distortion[i];
  fs << "]";
  fs << "tilt_deg" << camera.tilt_deg;
  fs << "focal_length_sigma" << camera.focal_length_sigma << "tilt_sigma_deg" << camera.tilt_sigma_deg;
  cv::Mat R;
  cv::eigen2cv(camera.R_cam_imu, R);
  fs << "R_cam_imu" << R;
  if (!camera.t_cam_imu.isZero()) {
    fs << "t_cam_imu"
       << "[:" << camera.t_cam_imu.x() << camera.t_cam_imu.y() << camera.t_cam_imu.z() << "]";
  }
  if (camera.imu_time_shift_us != 0) fs << "imu_time_shift_us" << static_cast<int>(camera.imu_time_shift_us);
  AtomicOutputFile file(path);
  file.write(fs.releaseAndGetString());
  file.commit();
}

}  // namespace evalt
