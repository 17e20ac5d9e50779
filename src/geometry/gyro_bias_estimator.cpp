#include "evalt/geometry/gyro_bias_estimator.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/LU>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

constexpr double deg = std::numbers::pi / 180;
/// A span's residual beyond this chi-square (3 degrees of freedom, 99.9 %) is an outlier.
constexpr double max_chi2 = 16.27;

/// The rotation vector (axis times angle) of a rotation matrix, exact also near the identity.
Eigen::Vector3d rotation_log(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-12) return 2 * q.vec();
  return 2 * std::atan2(s, q.w()) / s * q.vec();
}

}  // namespace

GyroBiasEstimator::GyroBiasEstimator(Config config) : config_(config) {
  const auto fail = [](const std::string& what, double v) {
    throw ConfigError("GyroBiasEstimator: " + what + ", got " + number_text(v));
  };
  if (config_.span_us <= 0 || config_.span_us > 600'000'000) {
    fail("span_us must be in (0, 600 s]", static_cast<double>(config_.span_us));
  }
  if (!(config_.attitude_sigma_deg > 0 && config_.attitude_sigma_deg <= 45)) {
    fail("attitude_sigma_deg must be in (0, 45]", config_.attitude_sigma_deg);
  }
  if (!(config_.prior_sigma_deg_s > 0 && config_.prior_sigma_deg_s <= 100)) {
    fail("prior_sigma_deg_s must be in (0, 100]", config_.prior_sigma_deg_s);
  }
  if (!(config_.rotation_sigma >= 0 && config_.rotation_sigma <= 1)) {
    fail("rotation_sigma must be in [0, 1]", config_.rotation_sigma);
  }
  const double prior = config_.prior_sigma_deg_s * deg;
  information_ = Eigen::Matrix3d::Identity() / (prior * prior);
}

void GyroBiasEstimator::update(const CameraRotation& rotation, const Eigen::Matrix3d& R_world_cam_at_end,
                               bool attitude_at_end) {
  if (!in_span_) {
    // The attitude at this slice's end starts the next span.
    if (!attitude_at_end || !R_world_cam_at_end.allFinite()) return;
    in_span_ = true;
    R_world_cam_start_ = R_world_cam_at_end;
    Q_.setIdentity();
    J_.setZero();
    span_us_ = 0;
    turn_rad_ = 0;
    return;
  }
  const Eigen::Matrix3d D = rotation.delta.toRotationMatrix();  // slice start <- slice end
  if (!D.allFinite() || !R_world_cam_at_end.allFinite() || !(rotation.interval_s > 0)) {
    in_span_ = false;  // a caller's NaN must not reach the normal equations, which keep it
    return;
  }
  Q_ = Q_ * D;
  J_ = D.transpose() * J_ + Eigen::Matrix3d::Identity() * rotation.interval_s;
  // In whole microseconds: summed in seconds, 80 slices of 25 ms fall short of 2 s.
  span_us_ += static_cast<std::int64_t>(std::llround(rotation.interval_s * 1e6));
  turn_rad_ += rotation_log(D).norm();
  if (span_us_ < config_.span_us || !attitude_at_end) return;
  const Eigen::Matrix3d Q_attitude = R_world_cam_start_.transpose() * R_world_cam_at_end;
  const Eigen::Vector3d residual = rotation_log(Q_.transpose() * Q_attitude);
  // The attitude's errors at both ends of the span, and what a scale or mounting error makes
  // of the rotation flown (not the net one: a spin turns far more than it ends up turned).
  const double sigma =
      std::hypot(std::sqrt(2.0) * config_.attitude_sigma_deg * deg, config_.rotation_sigma * turn_rad_);
  // A span that disagrees with what is learnt beyond its sigmas (an EKF's heading reset, a
  // glitch) is left out: one span carries far more than the prior, and it would stay.
  const Eigen::Vector3d innovation = residual + J_ * bias_;
  const Eigen::Matrix3d S = sigma * sigma * Eigen::Matrix3d::Identity() + J_ * covariance() * J_.transpose();
  const double chi2 = innovation.dot(S.lu().solve(innovation));
  if (!std::isfinite(chi2) || chi2 > max_chi2) {
    ++rejected_spans_;
  } else {
    information_ += J_.transpose() * J_ / (sigma * sigma);
    evidence_ -= J_.transpose() * residual / (sigma * sigma);
    bias_ = information_.lu().solve(evidence_);
    ++spans_;
    learnt_turn_rad_ += turn_rad_;
    learnt_s_ += static_cast<double>(span_us_) * 1e-6;
  }
  // This slice's end starts the next span: the spans share their ends, so the attitude's
  // errors there cancel along the chain rather than adding up.
  R_world_cam_start_ = R_world_cam_at_end;
  Q_.setIdentity();
  J_.setZero();
  span_us_ = 0;
  turn_rad_ = 0;
}

Eigen::Vector3d GyroBiasEstimator::bias_cam() const { return learnt() ? bias_ : Eigen::Vector3d::Zero(); }

Eigen::Matrix3d GyroBiasEstimator::covariance() const {
  const double systematic = learnt_s_ > 0 ? config_.rotation_sigma * learnt_turn_rad_ / learnt_s_ : 0.0;
  return information_.inverse() + systematic * systematic * Eigen::Matrix3d::Identity();
}

Eigen::Matrix3d GyroBiasEstimator::rate_error_covariance(const Eigen::Vector3d& rate) const {
  const double scale = config_.rotation_sigma * rate.norm();
  return covariance() + scale * scale * Eigen::Matrix3d::Identity();
}

CameraRotation GyroBiasEstimator::corrected(const CameraRotation& rotation) const {
  if (!learnt()) return rotation;
  CameraRotation out = rotation;
  out.mean_rate -= bias_;
  out.delta = (rotation.delta * quaternion_exp(-bias_ * rotation.interval_s)).normalized();
  return out;
}

}  // namespace evalt
