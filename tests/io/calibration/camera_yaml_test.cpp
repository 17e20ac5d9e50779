#include "evalt/io/calibration/camera_yaml.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>

#include <Eigen/Geometry>

#include "evalt/core/error.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

TEST(CameraYaml, RoundTrips) {
  test::TempDir dir;
  CameraModel c;
  c.resolution = {640, 480};
  // Values with every digit in use: a flight written to a folder and read back must run
  // exactly as it did in memory.
  c.fx = 0.5 * 640 / std::tan(0.5 * 71.6 * std::numbers::pi / 180);
  c.fy = c.fx * (1 + 1e-9);
  c.cx = 319.5 + 1.0 / 3;
  c.cy = 239.5 - 1.0 / 7;
  c.distortion = {-0.28, 0.09, 0.0008, -0.0005, -0.012 / 3};
  c.tilt_deg = 45.0 / 7;
  c.R_cam_imu = Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  c.focal_length_sigma = 0.002 / 3;
  c.tilt_sigma_deg = 0.1 / 7;
  write_camera_yaml(dir / "camera.yaml", c);
  const CameraModel back = read_camera_yaml(dir / "camera.yaml");
  EXPECT_EQ(back.resolution, c.resolution);
  EXPECT_EQ(back.fx, c.fx);
  EXPECT_EQ(back.fy, c.fy);
  EXPECT_EQ(back.cx, c.cx);
  EXPECT_EQ(back.cy, c.cy);
  EXPECT_EQ(back.distortion, c.distortion);
  EXPECT_EQ(back.tilt_deg, c.tilt_deg);
  EXPECT_EQ(back.R_cam_imu, c.R_cam_imu);
  EXPECT_EQ(back.focal_length_sigma, c.focal_length_sigma);
  EXPECT_EQ(back.tilt_sigma_deg, c.tilt_sigma_deg);
}

TEST(CameraYaml, HandWrittenFileWithoutRotationGetsIdentity) {
  test::TempDir dir;
  const auto p = dir.write("camera.yaml",
                           "%YAML:1.0\nwidth: 346\nheight: 260\nfx: 250.5\nfy: 251\ncx: 173\ncy: 130\n"
                           "dist: [0, 0, 0, 0, 0]\ntilt_deg: 30\n");
  const CameraModel c = read_camera_yaml(p);
  EXPECT_EQ(c.resolution, cv::Size(346, 260));
  EXPECT_EQ(c.fx, 250.5);
  EXPECT_EQ(c.fy, 251.0);  // an integer where a real is expected is fine
  EXPECT_TRUE(c.R_cam_imu.isIdentity());
  EXPECT_FALSE(c.has_distortion());
  // Without their keys, the calibration's sigmas are a checkerboard's and a measured mount's.
  EXPECT_EQ(c.focal_length_sigma, 0.005);
  EXPECT_EQ(c.tilt_sigma_deg, 0.5);
}

TEST(CameraYaml, EveryBadValueNamesFileAndKey) {
  test::TempDir dir;
  const std::string good =
      "%YAML:1.0\nwidth: 640\nheight: 480\nfx: 580\nfy: 585\ncx: 318\ncy: 243\n"
      "dist: [0, 0, 0, 0, 0]\ntilt_deg: 45\n";
  const auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  const std::pair<std::string, std::string> cases[] = {
      {replace("fx: 580\n", ""), "missing key 'fx'"},
      {replace("tilt_deg: 45\n", ""), "missing key 'tilt_deg'"},
      {replace("width: 640", "width: 640.5"), "key 'width' must be an integer"},
      {replace("fx: 580", "fx: abc"), "key 'fx' must be a number"},
      {replace("fx: 580", "fx: -580"), "fx must be in (0, 1e5)"},
      {replace("cx: 318", "cx: 900"), "cx must lie in [0, width]"},
      {replace("tilt_deg: 45", "tilt_deg: 120"), "tilt_deg must be -90..90"},
      {good + "focal_length_sigma: 0.8\n", "focal_length_sigma must be 0..0.5"},
      {good + "tilt_sigma_deg: -1\n", "tilt_sigma_deg must be 0..30"},
      {replace("dist: [0, 0, 0, 0, 0]", "dist: [0, 0, 0]"), "key 'dist' must be a sequence of 5"},
      {good + "tilt: 30\n", "unknown key 'tilt' (did you mean 'tilt_deg'?)"},
      {good + "R_cam_imu: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: [2, 0, 0, 0, 1, 0, 0, 0, 1]\n",
       "R_cam_imu must be a rotation matrix"},
      {good + "R_cam_imu: !!opencv-matrix\n  rows: 2\n  cols: 2\n  dt: d\n  data: [1, 0, 0, 1]\n",
       "key 'R_cam_imu' must be a 3x3 matrix"},
  };
  for (const auto& [text, expected] : cases) {
    const auto p = dir.write("camera.yaml", text);
    try {
      read_camera_yaml(p);
      ADD_FAILURE() << "accepted: " << expected;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("camera.yaml"), std::string::npos) << e.what();
    }
  }
}

TEST(CameraYaml, ARangeErrorNamesTheKeysLineAndColumn) {
  test::TempDir dir;
  const std::string text =
      "%YAML:1.0\nwidth: 640\nheight: 480\nfx: 1e300\nfy: 585\ncx: 318\ncy: 243\n"
      "dist: [0, 0, 0, 0, 0]\ntilt_deg: 45\n";
  try {
    read_camera_yaml(dir.write("camera.yaml", text));
    FAIL() << "accepted fx 1e300";
  } catch (const InputError& e) {
    EXPECT_EQ(e.position(), 4);
    EXPECT_EQ(e.column(), 5);
    EXPECT_EQ(e.message(), "camera: fx must be in (0, 1e5) pixels, got 1e+300");
  }
}

TEST(CameraYaml, TheModelDecidesTheProjectionEvenWithZeroCoefficients) {
  test::TempDir dir;
  const std::string pinhole =
      "%YAML:1.0\nwidth: 640\nheight: 480\nfx: 300\nfy: 300\ncx: 320\ncy: 240\n"
      "dist: [0, 0, 0, 0, 0]\ntilt_deg: 45\n";
  const std::string fisheye =
      "%YAML:1.0\nwidth: 640\nheight: 480\nfx: 300\nfy: 300\ncx: 320\ncy: 240\n"
      "distortion_model: equidistant\ndist: [0, 0, 0, 0]\ntilt_deg: 45\n";
  const CameraModel p = read_camera_yaml(dir.write("pinhole.yaml", pinhole));
  const CameraModel f = read_camera_yaml(dir.write("fisheye.yaml", fisheye));
  // A pixel 0.5 focal lengths off the axis: the pinhole's ray has that slope, the equidistant
  // one (r_d = theta) that angle.
  const cv::Point2d pixel(320 + 150, 240);
  EXPECT_NEAR(p.ray(pixel).x(), 0.5, 1e-12);
  EXPECT_NEAR(f.ray(pixel).x(), std::tan(0.5), 1e-9);
  EXPECT_NEAR(f.project(f.ray(pixel)).x, pixel.x, 1e-6);
  EXPECT_TRUE(f.has_distortion());
  EXPECT_FALSE(p.has_distortion());
  // fx 20 puts the corner at sqrt(320^2 + 240^2) / 20 = 20 rad from the axis: no ray reaches it.
  std::string wide = fisheye;
  const std::string focal = "fx: 300\nfy: 300";
  wide.replace(wide.find(focal), focal.size(), "fx: 20\nfy: 20");
  const std::string message = test::error_of([&] { read_camera_yaml(dir.write("wide.yaml", wide)); });
  EXPECT_NE(message.find("no ray reaches pixel"), std::string::npos) << message;
}

TEST(CameraYaml, GarbageAndMissingFilesAreInputErrors) {
  test::TempDir dir;
  EXPECT_THROW(read_camera_yaml(dir / "absent.yaml"), InputError);
  EXPECT_THROW(read_camera_yaml(dir.write("bad.yaml", "%YAML:1.0\nfx: [1, 2\n  : : :\n")), InputError);
  EXPECT_THROW(read_camera_yaml(dir.write("bin.yaml", std::string("\x00\x01\x02\xff", 4))), InputError);
  EXPECT_THROW(read_camera_yaml(dir.write("empty.yaml", "")), InputError);
}

/// The tiny flight's camera as Kalibr writes a camchain, with our `tilt_deg` added.
std::string camchain_of(const CameraModel& c, const std::string& extra = "  tilt_deg: 45\n") {
  std::string t = "cam0:\n  T_cam_imu:\n";
  char row[256];
  for (int r = 0; r < 3; ++r) {
    std::snprintf(row, sizeof row, "  - [%.17g, %.17g, %.17g, 0.0]\n", c.R_cam_imu(r, 0), c.R_cam_imu(r, 1),
                  c.R_cam_imu(r, 2));
    t += row;
  }
  t += "  - [0.0, 0.0, 0.0, 1.0]\n  cam_overlaps: []\n  camera_model: pinhole\n";
  std::snprintf(row, sizeof row,
                "  distortion_coeffs: [0.0, 0.0, 0.0, 0.0]\n  distortion_model: radtan\n"
                "  intrinsics: [%.17g, %.17g, %.17g, %.17g]\n",
                c.fx, c.fy, c.cx, c.cy);
  t += row;
  std::snprintf(row, sizeof row, "  resolution: [%d, %d]\n", c.resolution.width, c.resolution.height);
  t += row;
  t += "  rostopic: /dvs/events\n  timeshift_cam_imu: 0.0012345\n";
  return t + extra;
}

TEST(CameraYaml, AKalibrCamchainReadsAsItsOpenCVFile) {
  test::TempDir dir;
  const CameraModel tiny = read_camera_yaml(std::filesystem::path(EVALT_DATA_DIR) / "flight-tiny" / "camera.yaml");
  const CameraModel k = read_camera_yaml(dir.write("camchain.yaml", camchain_of(tiny)));
  EXPECT_EQ(k.resolution, tiny.resolution);
  EXPECT_EQ(k.fx, tiny.fx);
  EXPECT_EQ(k.fy, tiny.fy);
  EXPECT_EQ(k.cx, tiny.cx);
  EXPECT_EQ(k.cy, tiny.cy);
  EXPECT_EQ(k.distortion, tiny.distortion);
  EXPECT_EQ(k.tilt_deg, tiny.tilt_deg);
  EXPECT_EQ(k.R_cam_imu, tiny.R_cam_imu);
  EXPECT_EQ(k.imu_time_shift_us, 1235);  // 0.0012345 s, to the microsecond
  EXPECT_EQ(read_camera_yaml(dir / "camchain.yaml", 30.0).tilt_deg, 30.0);
  EXPECT_EQ(k.tilt_sigma_deg, 0.5);  // the calibration's sigmas: our keys in cam0, else defaults
  const CameraModel known = read_camera_yaml(dir.write(
      "known.yaml", camchain_of(tiny, "  tilt_deg: 45\n  tilt_sigma_deg: 0.1\n  focal_length_sigma: 0.002\n")));
  EXPECT_EQ(known.tilt_sigma_deg, 0.1);
  EXPECT_EQ(known.focal_length_sigma, 0.002);

  // Without our tilt the mounting is unknown: the message says how to give it.
  const auto no_tilt = dir.write("no_tilt.yaml", camchain_of(tiny, ""));
  EXPECT_EQ(read_camera_yaml(no_tilt, 20.0).tilt_deg, 20.0);
  try {
    read_camera_yaml(no_tilt);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--tilt-deg"), std::string::npos);
  }
  std::string omni = camchain_of(tiny);
  omni.replace(omni.find("camera_model: pinhole"), 21, "camera_model: omni");
  EXPECT_THROW(read_camera_yaml(dir.write("omni.yaml", omni)), InputError);
  std::string equi = camchain_of(tiny);
  equi.replace(equi.find("distortion_model: radtan"), 24, "distortion_model: equidistant");
  EXPECT_EQ(read_camera_yaml(dir.write("equi.yaml", equi)).distortion_model, DistortionModel::equidistant);
  std::string skew = camchain_of(tiny);
  skew.replace(skew.find("[0.0, 0.0, 0.0, 1.0]"), 20, "[0.0, 0.0, 0.5, 1.0]");
  EXPECT_THROW(read_camera_yaml(dir.write("skew.yaml", skew)), InputError);
}

TEST(CameraYaml, AKalibrFilesCoefficientsNeedTheirModel) {
  test::TempDir dir;
  const CameraModel tiny = read_camera_yaml(std::filesystem::path(EVALT_DATA_DIR) / "flight-tiny" / "camera.yaml");
  std::string without = camchain_of(tiny);
  without.replace(without.find("  distortion_model: radtan\n"), 27, "");
  without.replace(without.find("[0.0, 0.0, 0.0, 0.0]"), 20, "[-0.1, 0.01, 0.0, 0.0]");
  EXPECT_NE(test::error_of([&] {
              read_camera_yaml(dir.write("a.yaml", without));
            }).find("missing key 'cam0.distortion_model'"),
            std::string::npos);
  std::string none = camchain_of(tiny);
  none.replace(none.find("distortion_model: radtan"), 24, "distortion_model: none");
  EXPECT_EQ(read_camera_yaml(dir.write("b.yaml", none)).distortion, tiny.distortion);  // zeros: nothing lost
  none.replace(none.find("[0.0, 0.0, 0.0, 0.0]"), 20, "[-0.1, 0.01, 0.0, 0.0]");
  EXPECT_NE(test::error_of([&] {
              read_camera_yaml(dir.write("c.yaml", none));
            }).find("key 'cam0.distortion_coeffs' must be zero with distortion_model 'none'"),
            std::string::npos);
}

TEST(CameraYaml, TheEquidistantModelAndTheImuTimeShiftRoundTrip) {
  test::TempDir dir;
  CameraModel c;
  c.fx = c.fy = 300;
  c.cx = 320;
  c.cy = 240;
  c.distortion_model = DistortionModel::equidistant;
  c.distortion = {-0.01, 0.002, -0.0003, 0.00004, 0};
  c.imu_time_shift_us = -2500;
  write_camera_yaml(dir / "camera.yaml", c);
  const CameraModel back = read_camera_yaml(dir / "camera.yaml");
  EXPECT_EQ(back.distortion_model, DistortionModel::equidistant);
  EXPECT_EQ(back.distortion, c.distortion);
  EXPECT_EQ(back.imu_time_shift_us, -2500);
}

}  // namespace
}  // namespace evalt
