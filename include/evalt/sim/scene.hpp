#pragma once
/// @file
/// The world the simulated camera looks at: a textured ground plane and optional box
/// buildings, rendered as per-pixel log intensity.

#include <array>
#include <cstdint>
#include <filesystem>
#include <limits>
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
  /// As `sample`, with the intensity's derivatives: over world x and y (per metre), and over
  /// log2 of the footprint (0 where the footprint is beyond the finest or coarsest level).
  float sample(double x, double y, double footprint_m, Eigen::Vector3f& gradient) const;

private:
  friend class SceneRenderer;
  float sample(double x, double y, double footprint_m, float* gradient) const;
  /// As `sample`, given log2 of the footprint.
  float sample_octave(double x, double y, double log2_footprint, float* gradient) const;

  /// One mip level, as sampling reads it.
  struct Level {
    std::size_t offset = 0;  // of its first texel in the atlas
    int cols = 0, rows = 0;
    double texels_per_m = 1;
    bool power_of_two = false;  // periodic, wrapped with masks (the procedural tiles)
    bool mirror = false;
    /// Where texel (x, y) is in the atlas. A power-of-two tile stores with each texel the
    /// quad a bilinear read takes from there (x, y), (x + 1, y), (x, y + 1), (x + 1, y + 1),
    /// wrapped: one read of four floats; else the texels in rows of `cols`.
    std::size_t texel(int x, int y) const {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(x);
      return offset + (power_of_two ? 4 * i : i);
    }
    float bilinear(const float* atlas, double x_m, double y_m, float* gradient) const;
  };
  struct Mip {
    std::vector<float> atlas;   // every level's texels (Level::texel), level 0 (finest) first
    std::vector<Level> levels;  // views of `atlas`
    double log2_texel_m = 0;
    bool mirror = false;
    /// Per level, what the renderer's vector kernel gathers by each pixel's own level: texels
    /// per metre; the period in texels along u (columns) and v (rows), its inverse, and where
    /// a mirrored tile folds (the period for a periodic one); the level's first texel in
    /// `atlas` and the floats per row.
    static constexpr int max_levels = 32;
    struct Tables {
      std::array<float, max_levels> scale{}, inv_period_u{}, inv_period_v{};
      std::array<int, max_levels> period_u{}, period_v{}, fold_u{}, fold_v{}, offset{}, stride{};
    } tables;
    void build(std::vector<cv::Mat> chain, double texel_m, bool mirror);
    /// Trilinear: bilinear in the two levels around `lod` (octaves above level 0), blended.
    float sample(double x, double y, double lod, float* gradient) const;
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

/// How the camera moves, in the world frame (NED).
struct CameraMotion {
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          ///< m/s
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  ///< rad/s
};

/// Renders log intensity images of the scene for a camera pose.
class SceneRenderer {
public:
  /// Ground farther than this is not drawn: the sky's intensity instead.
  static constexpr double max_distance_m = 3000;

  SceneRenderer(const CameraModel& camera, const GroundTexture& texture, std::vector<Building> buildings = {});

  /// Writes log(intensity) of every pixel (CV_32F, camera resolution) seen from `position`
  /// (NED, metres) with orientation `R_world_cam`. Rows are rendered in parallel.
  void render(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position, cv::Mat& log_image) const;

  /// As `render`, and the time derivative of each pixel's log intensity while the camera moves
  /// with `motion` (CV_32F, 1/s): zero for the sky, exact for the rendered ground (its level of
  /// detail's drift included) but at the kinks between texels, NaN where a building is seen (not
  /// modelled). Over flat ground both come from the float kernel: the rate within
  /// 1e-3 (1 + |rate|) of the double shading's on 99.5 % of the pixels and more (float resolves a
  /// texel's coordinates to about 1e-4), and far off only at the odd pixel whose point float and
  /// double put on either side of a texel's edge.
  void render(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position, const CameraMotion& motion,
              cv::Mat& log_image, cv::Mat& log_rate) const;

  /// As `render`, rows `rows` only, into `log_image` (CV_32F, camera resolution) whose other rows
  /// stay as they are.
  void render_rows(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position, cv::Mat& log_image,
                   cv::Range rows) const;

  /// As `render` with the rates, rows `rows` only, into `log_image` and `log_rate` (CV_32F,
  /// camera resolution) whose other rows stay as they are.
  void render_rows(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position, const CameraMotion& motion,
                   cv::Mat& log_image, cv::Mat& log_rate, cv::Range rows) const;

  /// log(intensity) of the one pixel (x, y), as `render` writes it.
  float render_pixel(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position, int x, int y) const;

  /// Distance to what the pixel at normalised grid point (u, v in 0..1) sees; +inf for sky.
  double depth_at(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position, double u, double v) const;

  const CameraModel& camera() const noexcept { return camera_; }

private:
  struct Hit {
    enum What { sky, ground, building } what = sky;
    float intensity = 1.3f;  // linear; the sky's
    double distance = std::numeric_limits<double>::infinity();
    float gradient[3] = {0, 0, 0};  // as GroundTexture::sample's, when asked for
  };
  /// What world ray `d` from `p` sees.
  Hit shade(const Eigen::Vector3d& p, const Eigen::Vector3d& d, bool gradient) const;
  void render_rows(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position, const CameraMotion* motion,
                   cv::Mat& log_image, cv::Mat* log_rate, cv::Range rows) const;
  /// Over flat ground: `log_image`'s rows `rows`, or with `pixel`, that one pixel's value only.
  float render_ground(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position, cv::Mat* log_image,
                      cv::Range rows, cv::Point pixel, const CameraMotion* motion = nullptr,
                      cv::Mat* log_rate = nullptr) const;

  CameraModel camera_;
  const GroundTexture& texture_;
  std::vector<Building> buildings_;
  std::vector<float> rays_;  // unit rays per pixel (x, y, z), camera frame (distortion applied)
  Eigen::Map<const Eigen::Vector3f> ray(int x, int y) const {
    return Eigen::Map<const Eigen::Vector3f>(&rays_[3 * static_cast<std::size_t>(y * camera_.resolution.width + x)]);
  }
  double pixel_angle_;  // radians per pixel at the centre
};

}  // namespace evalt::sim
