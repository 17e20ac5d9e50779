#include "evalt/altitude/focus_of_expansion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Eigenvalues>

#include "evalt/core/error.hpp"

namespace evalt {

FocusOfExpansion::FocusOfExpansion(Config config) : config_(config) {
  if (config_.min_vectors < 3 || config_.min_vectors > 1'000'000) {
    throw ConfigError("FocusOfExpansion: min_vectors must be 3..1000000, got " + std::to_string(config_.min_vectors));
  }
  if (!(config_.max_residual_deg > 0 && config_.max_residual_deg <= 90)) {
    throw ConfigError("FocusOfExpansion: max_residual_deg must be in (0, 90], got " +
                      number_text(config_.max_residual_deg));
  }
  if (config_.iterations < 1 || config_.iterations > 50) {
    throw ConfigError("FocusOfExpansion: iterations must be 1..50, got " + std::to_string(config_.iterations));
  }
}

TravelDirection FocusOfExpansion::estimate(const DerotatedFlow& flow) {
  TravelDirection out;
  normals_.clear();
  flows_.clear();
  for (const DerotatedVector& v : flow.vectors) {
    const Eigen::Vector3d n = v.direction.cross(v.flow);
    const double norm = n.norm();
    // A vector without flow says nothing about where it points.
    if (!(norm > 1e-12) || !std::isfinite(norm) || !v.direction.allFinite()) continue;
    normals_.push_back(n / norm);
    flows_.push_back(v.flow / v.flow.norm());
  }
  const std::size_t count = normals_.size();
  if (count < static_cast<std::size_t>(config_.min_vectors)) return out;

  weights_.assign(count, 1.0);
  residuals_.resize(count);
  Eigen::Vector3d v = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();
  double scale = 0;
  for (int iteration = 0; iteration < config_.iterations; ++iteration) {
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < count; ++i) M.noalias() += weights_[i] * normals_[i] * normals_[i].transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(M);
    v = solver.eigenvectors().col(0);  // eigenvalues ascend
    eigenvalues = solver.eigenvalues();
    for (std::size_t i = 0; i < count; ++i) residuals_[i] = normals_[i].dot(v);
    scratch_.resize(count);
    for (std::size_t i = 0; i < count; ++i) scratch_[i] = std::abs(residuals_[i]);
    const auto mid = scratch_.begin() + static_cast<std::ptrdiff_t>(count / 2);
    std::nth_element(scratch_.begin(), mid, scratch_.end());
    scale = 1.4826 * *mid;
    // Tukey's biweight at 4.685 sigma; an exact fit (scale 0) keeps every vector.
    const double c = 4.685 * std::max(scale, 1e-9);
    for (std::size_t i = 0; i < count; ++i) {
      const double u = residuals_[i] / c;
      weights_[i] = std::abs(u) < 1 ? (1 - u * u) * (1 - u * u) : 0.0;
    }
  }
  // The flow points away from the direction of travel: d' = -(v - (v.d) d) / depth. Each
  // kept vector votes with its weight, whatever its size.
  double along = 0, weight = 0, squares = 0;
  int used = 0;
  for (std::size_t i = 0; i < count; ++i) {
    weight += weights_[i];
    squares += weights_[i] * residuals_[i] * residuals_[i];
    used += weights_[i] > 0 ? 1 : 0;
    along += weights_[i] * (flows_[i].dot(v) > 0 ? 1.0 : -1.0);
  }
  if (along > 0) v = -v;
  // Too few vectors, no clear sign, or planes that do not meet in one direction (a moving
  // scene, flow without translation): no direction, however many vectors there are.
  if (used < config_.min_vectors || !(weight > 2) || !(std::abs(along) > 0.5 * weight)) return out;
  if (!(std::sqrt(squares / weight) <= config_.max_residual_deg * std::numbers::pi / 180)) return out;
  // Across the direction the fit's information is the two larger eigenvalues of the weighted
  // scatter; the residuals' spread per unit weight scales it to an angle.
  const double sigma_r = std::sqrt(squares / (weight - 2));
  const double sigma = sigma_r / std::sqrt(std::max(eigenvalues(1), 1e-300));
  out.direction_cam = v.normalized();
  out.sigma_deg = std::min(180.0, sigma * 180 / std::numbers::pi);
  out.vectors_used = used;
  out.valid = std::isfinite(out.sigma_deg) && out.direction_cam.allFinite();
  return out;
}

}  // namespace evalt
