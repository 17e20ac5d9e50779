#pragma once
/// @file
/// Removing the flow that the camera's rotation alone causes (thesis section 4.4).
///
/// Sign convention, from first principles: a static point seen in unit direction d by a camera
/// moving with velocity V and rotating with rate w (both camera frame) moves on the unit sphere
/// as d_dot = -(V - (V.d) d) / D - w x d, D its distance. The derotators return the first term,
/// the translational flow p = d_dot + w x d = -(V - (V.d) d) / D, which pure rotation leaves at
/// zero and which pure translation makes inversely proportional to the distance.

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/types.hpp>

#include "evalt/flow/flow_field.hpp"
#include "evalt/geometry/camera_model.hpp"
#include "evalt/geometry/gyro_integrator.hpp"

namespace evalt {

/// One flow vector with the rotation removed.
struct DerotatedVector {
  std::uint32_t index = 0;  ///< of the vector in the FlowField it came from
  /// Unit direction of the feature in the camera frame at the middle of the interval.
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  /// Translational flow on the unit sphere, 1/s, tangent at `direction`.
  Eigen::Vector3d flow = Eigen::Vector3d::Zero();
  /// The same motion as a pixel displacement over the interval, pixels (what the adaptive
  /// slicer regulates).
  cv::Point2f displacement_px;
};

/// The derotated vectors of one slice pair.
struct DerotatedFlow {
  std::vector<DerotatedVector> vectors;
  std::int64_t t_from = 0, t_to = 0;  ///< mid-times of the two slices, microseconds

  /// Mean derotated displacement magnitude, pixels; 0 without vectors.
  double mean_displacement_px() const noexcept;
  void clear() noexcept {
    vectors.clear();
    t_from = t_to = 0;
  }
};

/// Which derotation to use.
enum class DerotationMethod {
  planar,      ///< thesis 4.4.2: subtract -(w x a) in the image plane, third component ignored
  quaternion,  ///< thesis 4.4.3: undo the integrated rotation on the end point's ray
  spherical,   ///< thesis 4.4.4: lift the flow to the unit sphere, subtract -(w x d) exactly
};

/// Parses "planar", "quaternion" or "spherical"; throws `ConfigError` otherwise.
DerotationMethod parse_derotation_method(std::string_view name);
std::string_view to_string(DerotationMethod method) noexcept;

/// The one interface of the three derotators. Every method lifts its result to the sphere with
/// the camera model (distortion included), so the altitude estimator sees one kind of input.
class Derotator {
public:
  virtual ~Derotator() = default;
  /// Derotates the vectors of `flow` listed in `kept` (all when `kept` is empty is *not*
  /// implied: pass the indices) using `rotation` over [flow.t_from, flow.t_to]. Replaces `out`.
  virtual void derotate(const FlowField& flow, std::span<const std::uint32_t> kept, const CameraRotation& rotation,
                        DerotatedFlow& out) const = 0;
  virtual DerotationMethod method() const noexcept = 0;
};

/// Makes the derotator of `method` for `camera` (copied).
std::unique_ptr<Derotator> make_derotator(DerotationMethod method, const CameraModel& camera);

/// Planar derotation (thesis 4.4.2): the rotational image velocity is taken as the first two
/// components of -(w x a), a the normalised ray, and subtracted from the measured velocity. It
/// ignores how the perspective division changes with rotation, so it is exact only at the
/// principal point and leaves a residual that grows towards the image border.
class PlanarDerotator final : public Derotator {
public:
  explicit PlanarDerotator(CameraModel camera) : camera_(std::move(camera)) {}
  void derotate(const FlowField& flow, std::span<const std::uint32_t> kept, const CameraRotation& rotation,
                DerotatedFlow& out) const override;
  DerotationMethod method() const noexcept override { return DerotationMethod::planar; }

private:
  CameraModel camera_;
};

/// Quaternion derotation (thesis 4.4.3): the end point's direction is rotated back by the
/// rotation composed from every gyro sample of the interval, as if the camera had not turned;
/// the remaining motion is translational. Exact for any rotation the gyro describes.
class QuaternionDerotator final : public Derotator {
public:
  explicit QuaternionDerotator(CameraModel camera) : camera_(std::move(camera)) {}
  void derotate(const FlowField& flow, std::span<const std::uint32_t> kept, const CameraRotation& rotation,
                DerotatedFlow& out) const override;
  DerotationMethod method() const noexcept override { return DerotationMethod::quaternion; }

private:
  CameraModel camera_;
};

/// Spherical derotation (thesis 4.4.4, the method the thesis found best): both end points are
/// lifted to unit directions (undistorted, with fx and fy each where they belong), their chord
/// over the interval is the flow on the sphere at the arc's midpoint, and the rotational flow
/// -(w x d) at that midpoint, w the mean gyro rate, is removed.
class SphericalDerotator final : public Derotator {
public:
  explicit SphericalDerotator(CameraModel camera) : camera_(std::move(camera)) {}
  void derotate(const FlowField& flow, std::span<const std::uint32_t> kept, const CameraRotation& rotation,
                DerotatedFlow& out) const override;
  DerotationMethod method() const noexcept override { return DerotationMethod::spherical; }

private:
  CameraModel camera_;
};

}  // namespace evalt
