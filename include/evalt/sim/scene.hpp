#pragma once
/// @file
/// The world the simulated camera looks at: a textured ground plane and optional box
/// buildings, rendered as per-pixel log intensity.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "evalt/geometry/camera_model.hpp"

namespace evalt::sim {

/// Ground texture: linear intensity as a function of world position, band-limited to the
/// footprint of the pixel that samples it (trilinear mip-mapping), so that detail finer than a
/// pixel averages out instead of aliasing into flicker, and hence into spurious events.
///
/// The procedural default has two tiled layers: fields, roads and patches over a 512 m tile
/// (0.5 m texels) multiplied by grass- and gravel-like detail over a 20.48 m tile (2 cm texels,
/// multi-octave noise plus clumps), which keeps corners visible from 50 m down to 1 m. A user
/// image replaces both, mirrored at its edges so the tiling has no seams.
class GroundTexture {
public:
  struct Config {
    std::uint64_t seed = 1;
    std::optional<std::filesystem::path> image;  ///< any image OpenCV reads; used in grey
    double image_metres_per_pixel = 0.05;        ///< scale of `image` on the ground, > 0
  };

  /// Builds the textures; throws `InputError` for an unreadable image.
  explicit GroundTexture(Config config);

  /// Linear intensity (about 0.02 .. 1.5) at world (x, y), metres, averaged over `footprint_m`.
  float sample(double x, double y, double footprint_m) const;

private:
  struct Mip {
    std::vector<cv::Mat> levels;  // CV_32F, level 0 finest
    double texel_m = 1;
    bool mirror = false;
    float sample(double x, double y, double footprint_m) const;
  };
  Mip fine_, coarse_;
  bool has_coarse_ = true;
};

/// A box building standing on the ground.
struct Building {
  double north_min, north_max, east_min, east_max;  ///< footprint, metres
  double height;                                    ///< metres
  float brightness;                                 ///< relative to the ground texture
};

/// Renders log intensity images of the scene for a camera pose.
class SceneRenderer {
public:
  SceneRenderer(const CameraModel& camera, const GroundTexture& texture, std::vector<Building> buildings = {});

  /// Writes log(intensity) of every pixel (CV_32F, camera resolution) seen from `position`
  /// (NED, metres) with orientation `R_world_cam`. Rows are rendered in parallel.
  void render(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position, cv::Mat& log_image) const;

  /// Distance to what the pixel at normalised grid point (u, v in 0..1) sees; +inf for sky.
  double depth_at(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position, double u, double v) const;

  const CameraModel& camera() const noexcept { return camera_; }

private:
  /// Intensity seen along world ray `d` from `p`, and the hit distance.
  float shade(const Eigen::Vector3d& p, const Eigen::Vector3d& d, double& distance) const;

  CameraModel camera_;
  const GroundTexture& texture_;
  std::vector<Building> buildings_;
  std::vector<Eigen::Vector3f> rays_;  // unit rays per pixel, camera frame (distortion applied)
  double pixel_angle_;                 // radians per pixel at the centre
};

}  // namespace evalt::sim
