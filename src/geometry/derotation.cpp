#include "evalt/geometry/derotation.hpp"

#include <cmath>
#include <string>

#include "evalt/core/enum_names.hpp"
#include "evalt/core/error.hpp"

namespace evalt {
namespace {

/// Pixel displacement over `dt` of a sphere flow `p` at unit direction `d`: the differential
/// of the pinhole projection (distortion's own differential is left out: this figure only
/// feeds the adaptive slicer's set point).
cv::Point2f sphere_to_pixels(const CameraModel& cam, const Eigen::Vector3d& d, const Eigen::Vector3d& p, double dt) {
  const double z = d.z();
  const double ax = (p.x() * z - d.x() * p.z()) / (z * z);
  const double ay = (p.y() * z - d.y() * p.z()) / (z * z);
  return {static_cast<float>(cam.fx * ax * dt), static_cast<float>(cam.fy * ay * dt)};
}

/// The unit-sphere velocity of the ray a moving with a_dot (a_dot.z = 0): the exact lift
/// P = (a_dot - (a_dot.d) d) / |a| of thesis equation 4.10.
Eigen::Vector3d lift(const Eigen::Vector3d& a, const Eigen::Vector3d& a_dot) {
  const double n = a.norm();
  const Eigen::Vector3d d = a / n;
  return (a_dot - a_dot.dot(d) * d) / n;
}

void begin(const FlowField& flow, std::span<const std::uint32_t> kept, DerotatedFlow& out) {
  out.vectors.clear();
  out.vectors.reserve(kept.size());
  out.t_from = flow.t_from;
  out.t_to = flow.t_to;
}

double interval_s(const FlowField& flow) {
  const double dt = flow.interval_s();
  if (!(dt > 0))
    throw ConfigError("derotation: the flow's interval must be positive, got " + std::to_string(dt) + " s");
  return dt;
}

}  // namespace

double DerotatedFlow::mean_displacement_px() const noexcept {
  if (vectors.empty()) return 0.0;
  double sum = 0;
  for (const auto& v : vectors) sum += std::hypot(v.displacement_px.x, v.displacement_px.y);
  return sum / static_cast<double>(vectors.size());
}

constexpr EnumName<DerotationMethod> derotation_names[] = {
    {DerotationMethod::planar, "planar"},
    {DerotationMethod::quaternion, "quaternion"},
    {DerotationMethod::spherical, "spherical"},
};

DerotationMethod parse_derotation_method(std::string_view name) {
  return parse_enum(derotation_names, name, "derotation method");
}

std::string_view to_string(DerotationMethod method) noexcept { return enum_name(derotation_names, method); }

std::unique_ptr<Derotator> make_derotator(DerotationMethod method, const CameraModel& camera) {
  camera.validate();
  switch (method) {
    case DerotationMethod::planar:
      return std::make_unique<PlanarDerotator>(camera);
    case DerotationMethod::quaternion:
      return std::make_unique<QuaternionDerotator>(camera);
    case DerotationMethod::spherical:
      return std::make_unique<SphericalDerotator>(camera);
  }
  throw ConfigError("unknown derotation method");
}

void PlanarDerotator::derotate(const FlowField& flow, std::span<const std::uint32_t> kept,
                               const CameraRotation& rotation, DerotatedFlow& out) const {
  const double dt = interval_s(flow);
  begin(flow, kept, out);
  const Eigen::Vector3d& w = rotation.mean_rate;
  for (const std::uint32_t i : kept) {
    const FlowVector& v = flow.vectors[i];
    const Eigen::Vector3d a0 = camera_.ray(v.start), a1 = camera_.ray(v.end);
    const Eigen::Vector3d a = 0.5 * (a0 + a1);
    Eigen::Vector3d a_dot = (a1 - a0) / dt;  // z stays 0: both rays have z = 1
    const Eigen::Vector3d rotational = -w.cross(a);
    a_dot.x() -= rotational.x();
    a_dot.y() -= rotational.y();
    DerotatedVector r;
    r.index = i;
    r.direction = a.normalized();
    r.flow = lift(a, a_dot);
    r.displacement_px = {static_cast<float>(camera_.fx * a_dot.x() * dt),
                         static_cast<float>(camera_.fy * a_dot.y() * dt)};
    out.vectors.push_back(r);
  }
}

void QuaternionDerotator::derotate(const FlowField& flow, std::span<const std::uint32_t> kept,
                                   const CameraRotation& rotation, DerotatedFlow& out) const {
  const double dt = interval_s(flow);
  begin(flow, kept, out);
  const Eigen::Matrix3d R = rotation.delta.toRotationMatrix();
  for (const std::uint32_t i : kept) {
    const FlowVector& v = flow.vectors[i];
    const Eigen::Vector3d d0 = camera_.direction(v.start);
    // The end direction expressed in the start's camera frame: as if the camera had not turned.
    const Eigen::Vector3d d1 = R * camera_.direction(v.end);
    DerotatedVector r;
    r.index = i;
    r.direction = (d0 + d1).normalized();
    const Eigen::Vector3d chord = (d1 - d0) / dt;
    r.flow = chord - chord.dot(r.direction) * r.direction;
    if (d1.z() > 0) {
      const cv::Point2d p1 = camera_.project(d1);
      r.displacement_px = {static_cast<float>(p1.x - v.start.x), static_cast<float>(p1.y - v.start.y)};
    } else {
      r.displacement_px = sphere_to_pixels(camera_, r.direction, r.flow, dt);
    }
    out.vectors.push_back(r);
  }
}

void SphericalDerotator::derotate(const FlowField& flow, std::span<const std::uint32_t> kept,
                                  const CameraRotation& rotation, DerotatedFlow& out) const {
  const double dt = interval_s(flow);
  begin(flow, kept, out);
  const Eigen::Vector3d& w = rotation.mean_rate;
  for (const std::uint32_t i : kept) {
    const FlowVector& v = flow.vectors[i];
    const Eigen::Vector3d d0 = camera_.direction(v.start), d1 = camera_.direction(v.end);
    DerotatedVector r;
    r.index = i;
    // The chord's direction is the tangent at the arc's midpoint, its length the arc's to
    // second order in the angle: the flow on the sphere at the middle of the interval.
    r.direction = (d0 + d1).normalized();
    Eigen::Vector3d p = (d1 - d0) / dt + w.cross(r.direction);
    p -= p.dot(r.direction) * r.direction;
    r.flow = p;
    r.displacement_px = sphere_to_pixels(camera_, r.direction, r.flow, dt);
    out.vectors.push_back(r);
  }
}

}  // namespace evalt
