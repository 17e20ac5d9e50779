#include "evalt/altitude/ground_plane_motion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "evalt/core/error.hpp"
#include "tukey_weights.hpp"

namespace evalt {

GroundPlaneMotion::GroundPlaneMotion(Config config) : config_(config) {
  const auto within = [](bool ok, const char* what, const std::string& value) {
    if (!ok) throw ConfigError(std::string("GroundPlaneMotion: ") + what + ", got " + value);
  };
  within(config_.min_vectors >= 3 && config_.min_vectors <= 1'000'000, "min_vectors must be 3..1000000",
         std::to_string(config_.min_vectors));
  within(config_.iterations >= 1 && config_.iterations <= 50, "iterations must be 1..50",
         std::to_string(config_.iterations));
  within(config_.max_residual_deg > 0 && config_.max_residual_deg <= 90, "max_residual_deg must be in (0, 90]",
         number_text(config_.max_residual_deg));
  within(config_.min_depression_deg >= 0 && config_.min_depression_deg < 90, "min_depression_deg must be in [0, 90)",
         number_text(config_.min_depression_deg));
}

TravelDirection GroundPlaneMotion::estimate(const DerotatedFlow& flow, const Eigen::Vector3d& ground_normal_cam) {
  TravelDirection out;
  bearings_.clear();
  flows_.clear();
  depth_scale_.clear();
  const Eigen::Vector3d n = ground_normal_cam.normalized();
  if (!n.allFinite()) return out;
  const double min_depression = std::sin(config_.min_depression_deg * std::numbers::pi / 180);
  for (const DerotatedVector& v : flow.vectors) {
    const Eigen::Vector3d d = v.direction.normalized();
    if (!d.allFinite() || !v.flow.allFinite()) continue;
    const double nd = n.dot(d);
    // Above the horizon there is no ground; near it the depth is unbounded.
    if (!(nd > min_depression)) continue;
    bearings_.push_back(d);
    flows_.push_back(v.flow - v.flow.dot(d) * d);
    depth_scale_.push_back(nd);
  }
  const std::size_t count = bearings_.size();
  if (count < static_cast<std::size_t>(config_.min_vectors)) return out;

  // Weighted least squares on the normal equations: with P = I - d d^T (idempotent) and
  // A = -(n.d) P, A^T A = (n.d)^2 P and A^T f = -(n.d) f for a tangent f.
  weights_.assign(count, 1.0);
  residuals_.resize(count);
  Eigen::Matrix3d M;
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  const auto solve = [&]() {
    M.setZero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < count; ++i) {
      if (weights_[i] == 0) continue;
      const Eigen::Vector3d& d = bearings_[i];
      const double s = depth_scale_[i];
      M.noalias() += (weights_[i] * s * s) * (Eigen::Matrix3d::Identity() - d * d.transpose());
      b.noalias() -= (weights_[i] * s) * flows_[i];
    }
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(M);
    if (lu.rank() < 3) return false;
    w = lu.solve(b);
    for (std::size_t i = 0; i < count; ++i) {
      const Eigen::Vector3d& d = bearings_[i];
      const Eigen::Vector3d model = -depth_scale_[i] * (w - w.dot(d) * d);
      residuals_[i] = (flows_[i] - model).norm();
    }
    return w.allFinite();
  };
  for (int round = 0; round < config_.iterations; ++round) {
    if (!solve()) return out;
    detail::tukey_weights(residuals_, scratch_, weights_, detail::sigma_per_median_length_2d);
  }
  if (!solve()) return out;

  double weight = 0, squares = 0, flow_squares = 0;
  int used = 0;
  for (std::size_t i = 0; i < count; ++i) {
    weight += weights_[i];
    squares += weights_[i] * residuals_[i] * residuals_[i];
    flow_squares += weights_[i] * flows_[i].squaredNorm();
    used += weights_[i] > 0 ? 1 : 0;
  }
  const double speed = w.norm();
  if (used < config_.min_vectors || !(weight > 2) || !(speed > 0)) return out;
  if (!(std::sqrt(squares / flow_squares) <= std::tan(config_.max_residual_deg * std::numbers::pi / 180))) return out;
  // Each vector has two tangent components; three unknowns. The covariance of w is the
  // per-component variance over M; across w it is an angle once divided by |w|.
  const double variance = squares / std::max(2 * weight - 3, 1.0);
  const Eigen::Vector3d u = w / speed;
  Eigen::Matrix<double, 3, 2> across;
  across.col(0) = u.unitOrthogonal();
  across.col(1) = u.cross(across.col(0)).normalized();
  const Eigen::Matrix2d covariance = variance * across.transpose() * M.inverse() * across;
  const double largest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(covariance).eigenvalues()(1);
  w_ = w;
  out.direction_cam = u;
  out.sigma_deg = std::min(180.0, std::sqrt(std::max(largest, 0.0)) / speed * 180 / std::numbers::pi);
  out.vectors_used = used;
  out.valid = std::isfinite(out.sigma_deg);
  return out;
}

}  // namespace evalt
