#include "evalt/io/text/yaml_reader.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "evalt/core/error.hpp"
#include "evalt/io/calibration/camera_yaml.hpp"
#include "evalt/pipeline/pipeline_config.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

/// `what()` of the InputError that reading `text` with `read` throws; empty when none.
template <class Read>
std::string error_of(const std::string& text, Read read) {
  test::TempDir dir;
  const auto p = dir.write("f.yaml", text);
  try {
    read(p);
  } catch (const InputError& e) {
    const std::string what = e.what();
    return what.substr(what.find("f.yaml"));
  }
  return "";
}

std::string config_error(const std::string& text) {
  return error_of(text, [](const std::filesystem::path& p) { read_pipeline_config(p); });
}

TEST(YamlReader, ErrorsNameTheLineAndColumn) {
  // Parse errors (OpenCV said only "parseValue" or "buf").
  EXPECT_EQ(config_error("%YAML:1.0\nslicer:\n  window_ms: [5\n"),
            "f.yaml:4:1: not a valid YAML config: end of sequence flow not found");
  EXPECT_EQ(config_error("slicer:\n  window_ms: 5\n bad: 1\n").rfind("f.yaml:3:", 0), 0u);
  // Bad values, at the value.
  EXPECT_EQ(config_error("%YAML:1.0\nfeatures:\n  max_corners: 15.5\n"),
            "f.yaml:3:16: key 'features.max_corners' must be an integer");
  EXPECT_EQ(config_error("tracker:\n  epsilon: \"0.01\"\n"), "f.yaml:2:12: key 'tracker.epsilon' must be a number");
  EXPECT_EQ(config_error("adaptive_slicing:\n  enabled: 2\n"),
            "f.yaml:2:12: key 'adaptive_slicing.enabled' must be 0 or 1");
  EXPECT_EQ(config_error("gyro_bias: [0.1, x, 0.3]\n"),
            "f.yaml:1:18: key 'gyro_bias' must be a sequence of 3 numbers (rad/s)");
  // Unknown keys, at the key.
  EXPECT_EQ(config_error("%YAML:1.0\nslicer:\n  window_msx: 5\n"),
            "f.yaml:3:3: unknown key 'slicer.window_msx' (did you mean 'slicer.window_ms'?)");
  EXPECT_EQ(config_error("slicer: 5\n"), "f.yaml:1:9: key 'slicer' must be a block of keys");
  // A key no slip makes: no suggestion, and the line quotes only its start.
  EXPECT_EQ(config_error("slicer:\n  " + std::string(1'000, 'w') + ": 5\n"),
            "f.yaml:2:3: unknown key 'slicer." + std::string(193, 'w') + "...'");
  EXPECT_EQ(config_error("slicer:\n  " + std::string(57, 'w') + ": 5\n"),
            "f.yaml:2:3: unknown key 'slicer." + std::string(57, 'w') + "' (did you mean 'slicer.window_ms'?)");
  // A range error a stage finds after reading names the key it is about, at its value.
  EXPECT_EQ(config_error("slicer:\n  window_ms: -5\n").rfind("f.yaml:2:14: key 'slicer.window_ms' must be", 0), 0u);
}

TEST(YamlReader, RefusesWhatOurFilesNeverNeed) {
  EXPECT_EQ(config_error("slicer:\n  window_ms: 5\n  window_ms: 6\n"),
            "f.yaml:3:3: duplicate key 'window_ms' (first at line 2)");
  EXPECT_EQ(config_error("a: &x 5\nslicer:\n  window_ms: *x\n"), "f.yaml:3:14: aliases (*name) are not supported");
  EXPECT_EQ(config_error("? [a, b]\n: 5\n"), "f.yaml:1:3: a key must be plain text, not a block or a list");
  EXPECT_EQ(config_error("slicer:\n  window_ms: 5\n---\nslicer:\n  window_ms: 6\n"),
            "f.yaml:3:1: holds more than one YAML document");
  EXPECT_EQ(config_error("- 1\n- 2\n"), "f.yaml:1:1: a config must be a block of keys (key: value lines)");
  EXPECT_EQ(config_error("tracker.window: 5\n"),
            "f.yaml:1:1: key 'tracker.window' must not contain '.': nest it as a block");
  EXPECT_EQ(config_error("tracker:\n  window: +-3\n"), "f.yaml:2:11: key 'tracker.window' must be an integer");
  EXPECT_EQ(config_error("sensors:\n  forget_above_samples: 15.5\n"),
            "f.yaml:2:25: key 'sensors.forget_above_samples' must be an integer");
  const std::string deep = "a: " + std::string(100, '[') + std::string(100, ']') + "\n";
  EXPECT_NE(config_error(deep).find("nested deeper than 64 levels"), std::string::npos);
  EXPECT_NE(config_error(std::string(2 << 20, '#')).find("too large for a config"), std::string::npos);
}

TEST(YamlReader, ReadsOpenCVsDialectAndPlainYaml) {
  test::TempDir dir;
  // FileStorage's header line and matrix tag, as write_camera_yaml and OpenCV tools write them.
  const std::string opencv =
      "%YAML:1.0\n---\nwidth: 160\nheight: 120\nfx: 1.1e+02\nfy: 110.\ncx: 7.95e+01\ncy: 59.5\n"
      "dist: [ 0., 0., 0., 0., 0. ]\ntilt_deg: 45.\nR_cam_imu: !!opencv-matrix\n   rows: 3\n   cols: 3\n"
      "   dt: d\n   data: [ 0., 1., 0., -1., 0.,\n       0., 0., 0., 1. ]\n";
  const CameraModel a = read_camera_yaml(dir.write("a.yaml", opencv));
  EXPECT_EQ(a.fx, 110.0);
  EXPECT_EQ(a.fy, 110.0);
  EXPECT_EQ(a.R_cam_imu(0, 1), 1.0);
  EXPECT_EQ(a.R_cam_imu(1, 0), -1.0);
  // The same camera in plain YAML 1.2: no header, the rotation as rows.
  const std::string plain =
      "width: 160\nheight: 120\nfx: 110\nfy: +110\ncx: 79.5\ncy: 59.5\ndist: [0, 0, 0, 0, 0]\ntilt_deg: 45\n"
      "R_cam_imu:\n  - [0, 1, 0]\n  - [-1, 0, 0]\n  - [0, 0, 1]\n";
  const CameraModel b = read_camera_yaml(dir.write("b.yaml", plain));
  EXPECT_EQ(b.R_cam_imu, a.R_cam_imu);
  EXPECT_EQ(b.cx, a.cx);
  // A UTF-8 byte order mark and CRLF line ends (files edited on Windows).
  std::string crlf = "\xEF\xBB\xBF";
  for (const char c : plain) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  EXPECT_EQ(read_camera_yaml(dir.write("c.yaml", crlf)).R_cam_imu, a.R_cam_imu);
  // An empty config is all defaults; `~` and an empty value are absent keys.
  EXPECT_NO_THROW(read_pipeline_config(dir.write("empty.yaml", "")));
  EXPECT_EQ(read_pipeline_config(dir.write("null.yaml", "slicer:\n  window_ms: ~\n")).slicer.window_us,
            PipelineConfig{}.slicer.window_us);
  // YAML's infinities and NaN parse, and no parameter takes them.
  EXPECT_EQ(config_error("tracker:\n  epsilon: .inf\n"), "f.yaml:2:12: key 'tracker.epsilon' must be a finite number");
  EXPECT_EQ(config_error("altitude:\n  max_altitude_m: .NaN\n"),
            "f.yaml:2:19: key 'altitude.max_altitude_m' must be a finite number");
}

TEST(YamlReader, TheBundledFilesRead) {
  const std::filesystem::path data = EVALT_DATA_DIR;
  EXPECT_NO_THROW(read_pipeline_config(data / "config.yaml"));
  EXPECT_NO_THROW(read_camera_yaml(data / "camera_dvxplorer_micro.yaml"));
  EXPECT_NO_THROW(read_camera_yaml(data / "flight-tiny" / "camera.yaml"));
}

}  // namespace
}  // namespace evalt
