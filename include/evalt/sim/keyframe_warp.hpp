#pragma once
/// @file
/// The images between two renders made by reprojection over the ground plane: each pixel's ray
/// at the pose in between meets the ground, and that ground point is read in both renders.
/// Several times cheaper than a render, and exact in its geometry for a flat world however far
/// the renders are apart, where a per-pixel interpolation in time is right only over a pixel or
/// so of image motion.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "evalt/geometry/camera_model.hpp"

namespace evalt::sim {

class SceneRenderer;

/// A rendered log-intensity image and the camera pose it shows the scene from.
struct RenderedView {
  const cv::Mat& log_image;  ///< CV_32F, the camera's resolution
  const Eigen::Matrix3d& R_world_cam;
  const Eigen::Vector3d& position;  ///< NED, metres
};

/// Makes the log-intensity image seen from a pose between two renders.
///
/// A pixel's ray from the pose in between meets the ground (z = 0) at X; X is read (bicubic)
/// in both renders and the two are blended by how far the pose is from each (the nearer weighs
/// more), so that the reads' blur, which depends on where between pixels X falls,
/// changes smoothly from one render to the next. A render itself is sharper than any
/// reprojection, so a simulation should never show one between reprojections: with renders 8
/// steps apart, the steps that did made about 1.5 times the events of those between
/// (`FlightSimulator` renders half a step after its images' times). Where only one render saw X (image motion
/// brought it in at an edge) that one is taken. Where neither did, where the ray sees the sky,
/// and in a block where the reprojection bends too much to interpolate, the pixel is rendered.
///
/// The positions in the renders are exact on a grid of `grid_px` and bilinear between, checked
/// at each block's centre against `max_grid_error_px`. Assumes a flat world: buildings are not
/// reprojected correctly (`FlightSimulator` refuses them). Rows are warped in parallel; the
/// result does not depend on the thread count.
class KeyframeWarp {
public:
  struct Config {
    int grid_px = 16;                ///< the reprojection is exact every this many pixels, >= 1
    double max_grid_error_px = 0.1;  ///< a block interpolated worse than this at its centre is rendered
  };

  /// `renderer` draws the pixels the renders do not cover; it must outlive this.
  KeyframeWarp(const CameraModel& camera, const SceneRenderer& renderer, Config config);
  KeyframeWarp(const CameraModel& camera, const SceneRenderer& renderer) : KeyframeWarp(camera, renderer, Config{}) {}

  /// Writes to `log_image` (CV_32F) the view from (`R_world_cam`, `position`), a fraction `s`
  /// (0..1) of the way from render `a` to render `b`.
  void warp(const RenderedView& a, const RenderedView& b, double s, const Eigen::Matrix3d& R_world_cam,
            const Eigen::Vector3d& position, cv::Mat& log_image);

  /// Pixels written so far, and of them those rendered rather than reprojected.
  std::int64_t pixels() const noexcept { return pixels_; }
  std::int64_t rendered_pixels() const noexcept { return rendered_pixels_; }

private:
  /// Where a ray of the pose in between meets the ground, seen in a render: pixel coordinates,
  /// or NaN where it does not meet the ground or lies behind that render's camera.
  cv::Point2f source(const Eigen::Vector3d& ray_world, const Eigen::Vector3d& position, const RenderedView& view) const;

  CameraModel camera_;
  const SceneRenderer& renderer_;
  Config config_;
  std::vector<int> node_x_, node_y_;          // grid columns and rows, pixels
  std::vector<Eigen::Vector3d> node_rays_;    // unit rays, camera frame, per node (row-major)
  std::vector<Eigen::Vector3d> centre_rays_;  // per block, at its centre
  std::vector<cv::Point2f> map_a_, map_b_;    // per node: the position in each render
  std::int64_t pixels_ = 0, rendered_pixels_ = 0;
};

}  // namespace evalt::sim
