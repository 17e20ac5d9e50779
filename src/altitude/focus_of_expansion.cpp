#include "evalt/altitude/focus_of_expansion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Eigenvalues>

#include "evalt/core/error.hpp"
#include "tukey_weights.hpp"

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

using detail::tukey_weights;

namespace {

/// |d x u|^2 for a unit bearing d, kept off zero: a feature on the direction has no plane.
double across_squared(const Eigen::Vector3d& d, const Eigen::Vector3d& u) {
  return std::max(1 - d.dot(u) * d.dot(u), 1e-9);
}

}  // namespace

void FocusOfExpansion::flow_across(const Eigen::Vector3d& u, std::vector<double>& residuals) const {
  residuals.resize(normals_.size());
  for (std::size_t i = 0; i < normals_.size(); ++i) {
    residuals[i] = normals_[i].dot(u) / std::sqrt(across_squared(bearings_[i], u));
  }
}

TravelDirection FocusOfExpansion::estimate(const DerotatedFlow& flow) {
  TravelDirection out;
  normals_.clear();
  bearings_.clear();
  flows_.clear();
  for (const DerotatedVector& v : flow.vectors) {
    const Eigen::Vector3d n = v.direction.cross(v.flow);
    const double norm = n.norm(), size = v.flow.norm();
    // A vector without flow says nothing about where it points.
    if (!(norm > 1e-12) || !std::isfinite(norm) || !std::isfinite(size) || !v.direction.allFinite()) continue;
    normals_.push_back(n);
    bearings_.push_back(v.direction.normalized());
    flows_.push_back(v.flow);
  }
  const std::size_t count = normals_.size();
  if (count < static_cast<std::size_t>(config_.min_vectors)) return out;

  // A start: the least eigenvector of the unit plane normals' scatter, reweighted. It is
  // biased towards the features' own bearings when the focus lies outside the image (noise
  // tilts every plane, and tilts towards the features cost least), so it only starts the fit.
  // Six rounds: from two, one slice of fifty with 20 % outliers ended 4.2 degrees off.
  residuals_.resize(count);
  weights_.assign(count, 1.0);
  Eigen::Vector3d v = Eigen::Vector3d::UnitZ();
  units_.resize(count);
  for (std::size_t i = 0; i < count; ++i) units_[i] = normals_[i].normalized();
  for (int round = 0; round < 6; ++round) {
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < count; ++i) M.noalias() += weights_[i] * units_[i] * units_[i].transpose();
    v = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(M).eigenvectors().col(0);
    for (std::size_t i = 0; i < count; ++i) residuals_[i] = units_[i].dot(v);
    tukey_weights(residuals_, scratch_, weights_);
  }

  // The fit: each vector's residual is its flow across the plane of its bearing and v,
  // r = (d x f) . v / |d x v|, in the flow's own units, so that a pixel of LK noise weighs
  // the same everywhere. Minimising sum w r^2 over unit v (Kanatani's FNS): the gradient is
  // (M - L) v with M = sum w n n^T / s, L = sum w r^2 / s (I - d d^T), s = |d x v|^2, and the
  // minimum is where that matrix has v as its eigenvector of eigenvalue 0.
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  const auto cost = [&](const std::vector<double>& residuals) {
    double sum = 0;
    for (std::size_t i = 0; i < count; ++i) sum += weights_[i] * residuals[i] * residuals[i];
    return sum;
  };
  for (int iteration = 0; iteration < config_.iterations; ++iteration) {
    flow_across(v, residuals_);
    tukey_weights(residuals_, scratch_, weights_);
    M.setZero();
    Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < count; ++i) {
      if (weights_[i] == 0) continue;
      const Eigen::Vector3d& d = bearings_[i];
      const double s = across_squared(d, v);
      M.noalias() += (weights_[i] / s) * normals_[i] * normals_[i].transpose();
      L.noalias() +=
          (weights_[i] * residuals_[i] * residuals_[i] / s) * (Eigen::Matrix3d::Identity() - d * d.transpose());
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(M - L);
    int nearest = 0;
    for (int k = 1; k < 3; ++k) {
      if (std::abs(solver.eigenvalues()(k)) < std::abs(solver.eigenvalues()(nearest))) nearest = k;
    }
    Eigen::Vector3d next = solver.eigenvectors().col(nearest);
    if (next.dot(v) < 0) next = -next;
    // Each step must lower the cost under this round's weights: near two small eigenvalues
    // the nearest to zero can be the wrong one, and rounding then picks which.
    flow_across(next, trial_);
    if (!(cost(trial_) < cost(residuals_))) break;
    const bool settled = (next - v).norm() < 1e-12;
    v = next;
    if (settled) break;
  }
  flow_across(v, residuals_);
  tukey_weights(residuals_, scratch_, weights_);

  // The flow points away from the direction of travel: d' = -(v - (v.d) d) / depth. Each
  // kept vector votes with its weight, whatever its size.
  double along = 0, weight = 0, squares = 0, flow_squares = 0;
  int used = 0;
  for (std::size_t i = 0; i < count; ++i) {
    weight += weights_[i];
    squares += weights_[i] * residuals_[i] * residuals_[i];
    flow_squares += weights_[i] * flows_[i].squaredNorm();
    used += weights_[i] > 0 ? 1 : 0;
    along += weights_[i] * (flows_[i].dot(v) > 0 ? 1.0 : -1.0);
  }
  if (along > 0) v = -v;
  // Too few vectors, no clear sign, or planes that do not meet in one direction (a moving
  // scene, flow without translation): no direction, however many vectors there are. The
  // residual is compared with the flow's own size: the angle by which the flow misses the
  // focus, root-mean-square.
  if (used < config_.min_vectors || !(weight > 2) || !(std::abs(along) > 0.5 * weight)) return out;
  if (!(std::sqrt(squares / flow_squares) <= std::tan(config_.max_residual_deg * std::numbers::pi / 180))) return out;
  // Across the direction the fit's information is M restricted to the plane across v; the
  // residuals' spread per unit weight scales it to an angle.
  Eigen::Matrix<double, 3, 2> across;
  across.col(0) = v.unitOrthogonal();
  across.col(1) = v.cross(across.col(0)).normalized();
  const Eigen::Matrix2d information = across.transpose() * M * across;
  const double least = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(information).eigenvalues()(0);
  const double sigma_r = std::sqrt(squares / (weight - 2));
  const double sigma = sigma_r / std::sqrt(std::max(least, 1e-300));
  out.direction_cam = v.normalized();
  out.sigma_deg = std::min(180.0, sigma * 180 / std::numbers::pi);
  out.vectors_used = used;
  out.valid = std::isfinite(out.sigma_deg) && out.direction_cam.allFinite();
  return out;
}

}  // namespace evalt
