#include "evalt/io/camera_yaml.hpp"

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
  try {
    cam.resolution = {yaml.required_integer("width"), yaml.required_integer("height")};
    cam.fx = yaml.required_number("fx");
    cam.fy = yaml.required_number("fy");
    cam.cx = yaml.required_number("cx");
    cam.cy = yaml.required_number("cy");
    cam.tilt_deg = yaml.required_number("tilt_deg");
    const cv::FileNode dist = yaml.required("dist");
    if (!dist.isSeq() || dist.size() != 5) yaml.fail("dist", "must be a sequence of 5 numbers (k1 k2 p1 p2 k3)");
    for (int i = 0; i < 5; ++i) {
      const cv::FileNode k = dist[i];
      if (!k.isReal() && !k.isInt()) yaml.fail("dist", "must be a sequence of 5 numbers");
      cam.distortion[static_cast<std::size_t>(i)] = static_cast<double>(k);
    }
    if (yaml.has("R_cam_imu")) {
      cv::Mat R;
      yaml.node("R_cam_imu") >> R;
      if (R.rows != 3 || R.cols != 3) yaml.fail("R_cam_imu", "must be a 3x3 matrix");
      R.convertTo(R, CV_64F);
      cv::cv2eigen(R, cam.R_cam_imu);
    }
    yaml.reject_unknown_keys();
  } catch (const cv::Exception& e) {
    yaml.fail("malformed value: " + std::string(e.err));
  }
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
