#pragma once
/// @file
/// The direction of travel from the derotated flow over ground whose plane is known: the
/// attitude gives the ground's normal in the camera frame, so every feature's depth is fixed up
/// to the one unknown altitude. The flow is then linear in the velocity over the altitude, three
/// numbers fitted on all vectors at once, where the focus of expansion leaves each feature its
/// own depth. With the focus far outside the image (a camera tilted down, a steep bank) that is
/// what keeps the direction well posed.

#include <vector>

#include <Eigen/Core>

#include "evalt/altitude/focus_of_expansion.hpp"
#include "evalt/geometry/derotation.hpp"

namespace evalt {

/// GroundPlaneMotion's parameters.
struct GroundPlaneMotionConfig {
  /// Fewest usable vectors for a direction, >= 3.
  int min_vectors = 8;
  /// Reweighting rounds of the robust fit (Tukey's biweight on the residuals' lengths), 1..50.
  int iterations = 8;
  /// The flow must fit the plane's motion within this root-mean-square angle, degrees (0..90;
  /// the residual's length over the flow's): as `FocusOfExpansionConfig::max_residual_deg`.
  double max_residual_deg = 10;
  /// Rays less far below the ground's horizon are not used, degrees (0..90): their depth grows
  /// without bound and their flow is a pixel or less.
  double min_depression_deg = 5;
};

/// Fits the camera's velocity over its altitude, w = v / h, to the derotated flow of flat
/// ground. A ground point on the unit bearing d lies at range h / (n.d), n the unit normal
/// towards the ground in the camera frame, so its translational flow on the sphere is
/// f = -(n.d) (I - d d^T) w: linear in w. The fit minimises sum of weight |f - f_model|^2
/// (the flow's own units, so a pixel of LK noise weighs the same everywhere), reweighted with
/// Tukey's biweight scaled by the median residual. Exact for noise-free flow of flat ground at
/// any attitude; a building or a moving object is an outlier. An error in n (the attitude's)
/// turns the direction by about as much.
class GroundPlaneMotion final {
public:
  using Config = GroundPlaneMotionConfig;

  /// Validates the config; throws `ConfigError` with the bad value.
  explicit GroundPlaneMotion(Config config = {});

  /// One slice's direction of travel (`direction_cam` the unit w) and its standard error;
  /// `ground_normal_cam` is the unit vector towards the ground in the camera frame.
  TravelDirection estimate(const DerotatedFlow& flow, const Eigen::Vector3d& ground_normal_cam);

  /// The last valid fit's w, the camera's velocity over its altitude, 1/s (camera frame).
  const Eigen::Vector3d& velocity_over_altitude() const noexcept { return w_; }

private:
  Config config_;
  std::vector<Eigen::Vector3d> bearings_, flows_;
  std::vector<double> depth_scale_, weights_, residuals_, scratch_;  // depth_scale_: n.d
  Eigen::Vector3d w_ = Eigen::Vector3d::Zero();
};

}  // namespace evalt
