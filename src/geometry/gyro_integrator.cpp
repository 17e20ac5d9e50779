#include "evalt/geometry/gyro_integrator.hpp"

#include <algorithm>
#include <cmath>

namespace evalt {

Eigen::Quaterniond quaternion_exp(const Eigen::Vector3d& v) {
  const double theta = v.norm();
  const double half = 0.5 * theta;
  // sin(x/2)/x by its series below 1e-4 rad: no division by a vanishing angle.
  const double k = theta < 1e-4 ? 0.5 - theta * theta / 48.0 : std::sin(half) / theta;
  Eigen::Quaterniond q(std::cos(half), k * v.x(), k * v.y(), k * v.z());
  q.normalize();
  return q;
}

Eigen::Vector3d GyroIntegrator::rate_cam(const ImuSample& s) const {
  return config_.R_cam_imu * (Eigen::Vector3d(s.gx, s.gy, s.gz) - config_.bias);
}

std::optional<CameraRotation> GyroIntegrator::rotation(std::span<const ImuSample> samples, std::int64_t t_from,
                                                       std::int64_t t_to) const {
  if (t_to <= t_from || samples.empty()) return std::nullopt;
  if (samples.front().t > t_from || samples.back().t < t_to) return std::nullopt;
  const auto by_time = [](const ImuSample& s, std::int64_t t) { return s.t < t; };
  // Last sample at or before t_from.
  auto first = std::lower_bound(samples.begin(), samples.end(), t_from, by_time);
  if (first == samples.end() || first->t > t_from) --first;

  const auto rate_at = [&](auto it, std::int64_t t) -> Eigen::Vector3d {
    // Linear interpolation between *it and the next sample.
    const Eigen::Vector3d w0 = rate_cam(*it);
    const auto next = std::next(it);
    if (next == samples.end() || next->t == it->t) return w0;
    const double a = static_cast<double>(t - it->t) / static_cast<double>(next->t - it->t);
    return w0 + a * (rate_cam(*next) - w0);
  };

  CameraRotation out;
  out.interval_s = static_cast<double>(t_to - t_from) * 1e-6;
  Eigen::Vector3d integral = Eigen::Vector3d::Zero();
  std::int64_t t = t_from;
  Eigen::Vector3d w = rate_at(first, t_from);
  for (auto it = first; t < t_to; ++it) {
    const auto next = std::next(it);
    const std::int64_t t_next = (next == samples.end()) ? t_to : std::min(next->t, t_to);
    if (t_next <= t) continue;
    const Eigen::Vector3d w_next = t_next == t_to ? rate_at(it, t_to) : rate_cam(*next);
    const double dt = static_cast<double>(t_next - t) * 1e-6;
    const Eigen::Vector3d step = 0.5 * (w + w_next) * dt;
    integral += step;
    // C(t + dt) = C(t) exp(step): increments multiply on the right, in time order.
    out.delta = out.delta * quaternion_exp(step);
    t = t_next;
    w = w_next;
  }
  out.delta.normalize();
  out.mean_rate = integral / out.interval_s;
  return out;
}

}  // namespace evalt
