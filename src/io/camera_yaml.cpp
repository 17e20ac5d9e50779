#include "evalt/io/camera_yaml.hpp"

#include <algorithm>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/io/yaml_reader.hpp"

namespace evalt {

CameraModel read_camera_yaml(const std::filesystem::path& path) {
  const YamlReader yaml(path, "camera file");
  CameraModel cam;
  cam.resolution = {yaml.required_integer("width"), yaml.required_integer("height")};
  cam.fx = yaml.required_number("fx");
  cam.fy = yaml.required_number("fy");
  cam.cx = yaml.required_number("cx");
  cam.cy = yaml.required_number("cy");
  cam.tilt_deg = yaml.required_number("tilt_deg");
  const auto dist = yaml.read_numbers("dist", 5, "k1 k2 p1 p2 k3");
  if (!dist) yaml.fail("missing key 'dist'");
  std::copy(dist->begin(), dist->end(), cam.distortion.begin());
  if (const auto R = yaml.read_matrix("R_cam_imu", 3, 3)) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) cam.R_cam_imu(r, c) = (*R)[static_cast<std::size_t>(3 * r + c)];
    }
  }
  yaml.reject_unknown_keys();
  try {
    cam.validate();
  } catch (const ConfigError& e) {
    yaml.fail(e.what());
  }
  return cam;
}

void write_camera_yaml(const std::filesystem::path& path, const CameraModel& camera) {
  camera.validate();
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "width" << camera.resolution.width << "height" << camera.resolution.height;
  fs << "fx" << camera.fx << "fy" << camera.fy << "cx" << camera.cx << "cy" << camera.cy;
  fs << "dist"
     << "[:";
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
