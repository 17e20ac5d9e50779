#include "evalt/altitude/altitude_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <string>
#include <utility>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "evalt/core/enum_names.hpp"
#include "evalt/core/error.hpp"
#include "evalt/geometry/frames.hpp"

namespace evalt {
namespace {

constexpr double deg = std::numbers::pi / 180.0;

double median_of(std::vector<double>& v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  const double upper = *mid;
  const double lower = *std::max_element(v.begin(), mid);
  return 0.5 * (lower + upper);
}

/// The weighted median of `values`: the smallest whose weight, with those of the smaller ones,
/// reaches half the total; where they make exactly half, midway to the next, so that equal
/// weights give `median_of`'s answer. `pairs` is scratch.
double weighted_median_of(const std::vector<double>& values, const std::vector<double>& weights,
                          std::vector<std::pair<double, double>>& pairs) {
  pairs.clear();
  double total = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    pairs.emplace_back(values[i], weights[i]);
    total += weights[i];
  }
  std::sort(pairs.begin(), pairs.end());
  const double half = 0.5 * total, tie = 1e-12 * total;
  double sum = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    sum += pairs[i].second;
    if (sum < half - tie) continue;
    if (sum <= half + tie && i + 1 < pairs.size()) return 0.5 * (pairs[i].first + pairs[i + 1].first);
    return pairs[i].first;
  }
  return pairs.back().first;
}

}  // namespace

constexpr EnumName<AltitudeAggregation> aggregation_names[] = {
    {AltitudeAggregation::thesis_mean, "thesis-mean"},
    {AltitudeAggregation::median, "median"},
    {AltitudeAggregation::ground_plane_ls, "ground-plane-ls"},
};

AltitudeAggregation parse_altitude_aggregation(std::string_view name) {
  return parse_enum(aggregation_names, name, "altitude aggregation");
}

std::string_view to_string(AltitudeAggregation a) noexcept { return enum_name(aggregation_names, a); }

AltitudeEstimator::AltitudeEstimator(Config config) : config_(config), R_body_cam_(R_body_cam(config.tilt_deg * deg)) {
  const auto range = [](double v, double lo, double hi, const char* what) {
    if (!(v >= lo && v <= hi)) {
      throw ConfigError(std::string("AltitudeEstimator: ") + what + " must be " + number_text(lo) + ".." +
                        number_text(hi) + ", got " + number_text(v));
    }
  };
  range(config_.tilt_deg, -90, 90, "tilt_deg");
  range(config_.min_depression_deg, 0, 89, "min_depression_deg");
  range(config_.min_angle_from_velocity_deg, 0, 89, "min_angle_from_velocity_deg");
  range(config_.max_altitude_m, 1e-3, 1e5, "max_altitude_m");
  range(config_.angle_of_attack_deg, -20, 20, "angle_of_attack_deg");
  range(config_.speed_sigma_mps, 0, 100, "speed_sigma_mps");
  range(config_.min_relative_sigma, 0, 1, "min_relative_sigma");
  range(config_.attitude_sigma_deg, 0, 30, "attitude_sigma_deg");
  range(config_.gyro_bias_sigma_deg_s, 0, 30, "gyro_bias_sigma_deg_s");
  range(config_.focal_length_sigma, 0, 0.5, "focal_length_sigma");
  range(config_.tilt_sigma_deg, 0, 30, "tilt_sigma_deg");
  range(config_.flow_scale_sigma_per_px, 0, 1, "flow_scale_sigma_per_px");
  range(config_.flow_scale_exact_px, 0, 1000, "flow_scale_exact_px");
  range(config_.sparse_flow_sigma, 0, 10, "sparse_flow_sigma");
  range(config_.sparse_density, 0, 1000, "sparse_density");
  range(config_.short_flow_sigma, 0, 10, "short_flow_sigma");
  range(config_.short_flow_px, 0, 1000, "short_flow_px");
  range(config_.min_feature_flow_px, 0, 1000, "min_feature_flow_px");
  range(config_.max_flow_angle_deg, 0, 90, "max_flow_angle_deg");
  range(config_.max_cross_flow_px, 0, 100, "max_cross_flow_px");
  range(config_.known_direction_sigma_deg, 0, 180, "known_direction_sigma_deg");
  if (config_.min_features < 1) {
    throw ConfigError("AltitudeEstimator: min_features must be >= 1, got " + std::to_string(config_.min_features));
  }
}

Eigen::Vector3d velocity_along_nose(double airspeed, double angle_of_attack_deg) {
  const double aoa = angle_of_attack_deg * deg;
  return airspeed * Eigen::Vector3d(std::cos(aoa), 0, std::sin(aoa));
}

AltitudeEstimate AltitudeEstimator::estimate(const DerotatedFlow& flow, const FlightState& state) {
  AltitudeEstimate out;
  out.mean_flow_px = flow.mean_displacement_px();
  h_.clear();
  g_.clear();
  p_.clear();
  d_.clear();
  lengths_.clear();
  pixels_.clear();
  direction_known_ = state.velocity_body && std::max(state.angle_of_attack_sigma_deg, state.sideslip_sigma_deg) <=
                                                config_.known_direction_sigma_deg;
  const Eigen::Vector3d V_body =
      state.velocity_body ? *state.velocity_body : velocity_along_nose(state.airspeed, config_.angle_of_attack_deg);
  if (!(V_body.norm() > 0.1) || !V_body.allFinite()) return out;  // no translation, no depth
  const Eigen::Vector3d V = R_body_cam_.transpose() * V_body;
  const Eigen::Matrix3d R_level_body = R_world_body(state.roll, state.pitch);
  const Eigen::Matrix3d R_world_cam = R_level_body * R_body_cam_;
  out.down_speed_mps = (R_level_body * V_body).z();
  const double min_down = std::sin(config_.min_depression_deg * deg);
  const double min_perp = std::sin(config_.min_angle_from_velocity_deg * deg) * V.norm();

  for (const DerotatedVector& v : flow.vectors) {
    const Eigen::Vector3d& d = v.direction;
    const double cos_phi = (R_world_cam * d).z();  // down component: cos of the angle to the vertical
    if (cos_phi < min_down) continue;
    const Eigen::Vector3d V_perp = V - V.dot(d) * d;
    const double perp = V_perp.norm();
    if (perp < min_perp) continue;
    const double p = flow_length(V_perp, perp, v.flow);
    if (!(p > 0) || !std::isfinite(p)) continue;
    if (off_direction(v, V_perp, perp)) continue;
    h_.push_back(perp / p * cos_phi);
    g_.push_back(-cos_phi * V_perp);
    p_.push_back(v.flow);
    d_.push_back(d);
    lengths_.push_back(p);
    const double pixels = std::hypot(v.displacement_px.x, v.displacement_px.y);
    pixels_.push_back(std::isfinite(pixels) ? pixels : 0.0);
  }
  out.features_used = static_cast<int>(h_.size());
  if (out.features_used < config_.min_features) return out;

  std::optional<double> h;
  switch (config_.aggregation) {
    case AltitudeAggregation::thesis_mean:
      h = std::accumulate(h_.begin(), h_.end(), 0.0) / static_cast<double>(h_.size());
      break;
    case AltitudeAggregation::median:
      h = median_of_features();
      break;
    case AltitudeAggregation::ground_plane_ls:
      h = ground_plane_ls();
      break;
  }
  if (!(h && std::isfinite(*h) && *h > 0 && *h <= config_.max_altitude_m)) return out;
  out.altitude_m = h;
  // The spread of the evidence in log altitude, where the errors of depth from flow are
  // multiplicative; the median's standard error from it.
  // Weighed, the spread is the weighted median's of the deviations and the count the
  // effective one, (sum w)^2 / sum w^2.
  std::vector<double>& deviations = residuals_;
  deviations.resize(h_.size());
  double spread = 0, count = static_cast<double>(h_.size());
  if (weighed()) {  // the median's weights are set
    const double centre = std::log(*h);
    for (std::size_t i = 0; i < h_.size(); ++i) deviations[i] = std::abs(std::log(h_[i]) - centre);
    spread = 1.4826 * weighted_median_of(deviations, weights_, weighted_);
    double sum = 0, squares = 0;
    for (const double w : weights_) {
      sum += w;
      squares += w * w;
    }
    if (squares > 0) count = sum * sum / squares;
  } else {
    for (std::size_t i = 0; i < h_.size(); ++i) deviations[i] = std::log(h_[i]);
    const double centre = median_of(deviations);
    for (double& x : deviations) x = std::abs(x - centre);
    spread = 1.4826 * median_of(deviations);
  }
  const double evidence = 1.2533 * spread / std::sqrt(count);
  const double given = std::isfinite(state.velocity_relative_sigma) ? std::max(state.velocity_relative_sigma, 0.0) : 0;
  const double speed = state.velocity_body ? given : config_.speed_sigma_mps / V_body.norm();  // |V| > 0.1 here
  const double floor = config_.min_relative_sigma;
  out.sigma_m = *h * std::sqrt(evidence * evidence + speed * speed + floor * floor);
  out.velocity_relative_sigma = speed;
  out.model_error = model_error(V_body, state, out.mean_flow_px);
  return out;
}

bool AltitudeEstimator::weighed() const noexcept {
  return direction_known_ && config_.min_feature_flow_px > 0 && config_.aggregation == AltitudeAggregation::median;
}

double AltitudeEstimator::median_of_features() {
  if (!weighed()) {
    scratch_.assign(h_.begin(), h_.end());
    return median_of(scratch_);
  }
  // The flow each feature shows at the slice's altitude, in pixels: its |g_i| times the pixels
  // per unit of g that the features show, their median (one scale, so that no feature's own
  // tracking error sets its weight). A second pass takes that scale's median with the first
  // pass's weights: in a bank most features are the far rays that LK reads long, and their
  // plain median would lengthen every q.
  scratch_.resize(h_.size());
  weights_.resize(h_.size());
  const auto pixels_per_g = [&] {  // into scratch_, which the medians reorder
    for (std::size_t i = 0; i < h_.size(); ++i) scratch_[i] = pixels_[i] / std::max(g_[i].norm(), 1e-12);
  };
  const double knee2 = config_.min_feature_flow_px * config_.min_feature_flow_px;
  double total = 0;
  const auto weigh = [&](double px_per_g) {
    total = 0;
    for (std::size_t i = 0; i < h_.size(); ++i) {
      const double q = px_per_g * g_[i].norm();
      weights_[i] = std::min(1.0, q * q / knee2);
      total += weights_[i];
    }
  };
  pixels_per_g();
  weigh(median_of(scratch_));
  if (total > 0) {
    pixels_per_g();
    weigh(weighted_median_of(scratch_, weights_, weighted_));
  }
  if (!(total > 0)) weights_.assign(h_.size(), 1.0);  // no displacement given: all alike
  return weighted_median_of(h_, weights_, weighted_);
}

bool AltitudeEstimator::off_direction(const DerotatedVector& v, const Eigen::Vector3d& V_perp,
                                      double perp) const noexcept {
  if (!direction_known_ || !(config_.max_flow_angle_deg > 0) || !(perp > 0)) return false;
  const double length = v.flow.norm();
  const double along = -V_perp.dot(v.flow) / perp;  // along the direction the velocity predicts
  if (!std::isfinite(along) || !(length > 0)) return true;
  // A track flowing against the prediction is off by its whole length.
  const double off = along > 0 ? std::sqrt(std::max(length * length - along * along, 0.0)) : length;
  const double limit = along > 0 ? std::tan(config_.max_flow_angle_deg * deg) * along : 0.0;
  // Pixels per unit of flow, to judge the track's error in the tracker's own units; without
  // them (a vector not from a tracker), the angle alone.
  const double px = std::hypot(v.displacement_px.x, v.displacement_px.y) / length;
  if (!(px > 0) || !std::isfinite(px)) return !(off <= limit);
  return !(off * px <= std::max(limit * px, config_.max_cross_flow_px));
}

double AltitudeEstimator::flow_length(const Eigen::Vector3d& V_perp, double perp,
                                      const Eigen::Vector3d& flow) const noexcept {
  // A static point's bearing moves along -V_perp at |V_perp| / depth.
  if (!projecting()) return flow.norm();
  return perp > 0 ? -V_perp.dot(flow) / perp : 0.0;
}

double ModelErrorBudget::total() const noexcept {
  return std::sqrt(velocity * velocity + flow_scale * flow_scale + camera * camera + attitude * attitude +
                   rotation * rotation);
}

double AltitudeEstimator::median_altitude(const Eigen::Vector3d& V_body, const Eigen::Matrix3d& R_level_body,
                                          const Eigen::Matrix3d& R_body_cam, const Eigen::Vector3d& rate_error) {
  const Eigen::Vector3d V = R_body_cam.transpose() * V_body;
  const Eigen::Matrix3d R_world_cam = R_level_body * R_body_cam;
  const bool rotated = !rate_error.isZero(0);
  scratch_.resize(d_.size());
  for (std::size_t i = 0; i < d_.size(); ++i) {
    const Eigen::Vector3d& d = d_[i];
    // A ray moved above the horizon would meet no ground: held just below it.
    const double cos_phi = std::max((R_world_cam * d).z(), 1e-3);
    const Eigen::Vector3d V_perp = V - V.dot(d) * d;
    const double perp = V_perp.norm();
    // Projected, the length moves with the velocity; a flow turned against the moved
    // direction reads as ground far away. A bearing turns at -w x d: derotated by w + e, the
    // flow keeps e x d.
    const double length =
        rotated || projecting() ? flow_length(V_perp, perp, p_[i] + rate_error.cross(d)) : lengths_[i];
    scratch_[i] = std::max(perp / std::max(length, 1e-12) * cos_phi, 1e-9);
  }
  return weighed() ? weighted_median_of(scratch_, weights_, weighted_) : median_of(scratch_);
}

ModelErrorBudget AltitudeEstimator::model_error(const Eigen::Vector3d& V_body, const FlightState& state,
                                                double mean_flow_px) {
  const Eigen::Matrix3d R_level = R_world_body(state.roll, state.pitch);
  const double base = std::log(median_altitude(V_body, R_level, R_body_cam_));
  // The larger of the two one-sided changes of ln h: a sideslip's is of second order in level
  // flight and of the same sign both ways, which a central difference would call nothing.
  const auto change = [&](double sigma, const auto& altitude_moved_by) {
    if (!(sigma > 0)) return 0.0;
    return std::max(std::abs(std::log(altitude_moved_by(sigma)) - base),
                    std::abs(std::log(altitude_moved_by(-sigma)) - base));
  };
  const auto turned = [&](const Eigen::Vector3d& axis) {
    return [&, axis](double angle) {
      return median_altitude(Eigen::AngleAxisd(angle, axis) * V_body, R_level, R_body_cam_);
    };
  };
  ModelErrorBudget b;
  const double speed =
      state.speed_relative_sigma >= 0 ? state.speed_relative_sigma : config_.speed_sigma_mps / V_body.norm();
  const double aoa = change(state.angle_of_attack_sigma_deg * deg, turned(Eigen::Vector3d::UnitY()));
  const double sideslip = change(state.sideslip_sigma_deg * deg, turned(Eigen::Vector3d::UnitZ()));
  b.velocity = std::sqrt(speed * speed + aoa * aoa + sideslip * sideslip);
  const double attitude = config_.attitude_sigma_deg * deg;
  const double roll = change(attitude, [&](double e) {
    return median_altitude(V_body, R_world_body(state.roll + e, state.pitch), R_body_cam_);
  });
  const double pitch = change(attitude, [&](double e) {
    return median_altitude(V_body, R_world_body(state.roll, state.pitch + e), R_body_cam_);
  });
  b.attitude = std::hypot(roll, pitch);
  const double tilt = change(config_.tilt_sigma_deg * deg, [&](double e) {
    return median_altitude(V_body, R_level, R_body_cam((config_.tilt_deg * deg) + e));
  });
  b.camera = std::hypot(config_.focal_length_sigma, tilt);
  double rotation = 0;
  const auto add_rotation = [&](const Eigen::Vector3d& axis, double sigma) {
    const double about =
        change(sigma, [&](double e) { return median_altitude(V_body, R_level, R_body_cam_, e * axis); });
    rotation += about * about;
  };
  if (state.rate_error_covariance) {
    // Along the covariance's principal axes, where the errors are independent.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> axes(*state.rate_error_covariance);
    for (int k = 0; k < 3; ++k) {
      add_rotation(axes.eigenvectors().col(k), std::sqrt(std::max(axes.eigenvalues()(k), 0.0)));
    }
  } else {
    for (int axis = 0; axis < 3; ++axis) {
      add_rotation(Eigen::Vector3d::Unit(axis), config_.gyro_bias_sigma_deg_s * deg);
    }
  }
  b.rotation = std::sqrt(rotation);
  const double beyond = std::max(0.0, mean_flow_px - config_.flow_scale_exact_px);
  const double sparse =
      state.event_density >= 0 && state.event_density < config_.sparse_density
          ? config_.sparse_flow_sigma * (config_.sparse_density / std::max(state.event_density, 1e-9) - 1)
          : 0.0;
  const double short_flow = mean_flow_px < config_.short_flow_px
                                ? config_.short_flow_sigma * (config_.short_flow_px / std::max(mean_flow_px, 0.1) - 1)
                                : 0.0;
  b.flow_scale = std::hypot(std::hypot(config_.flow_scale_sigma_per_px * beyond, sparse), short_flow);
  return b;
}

std::optional<double> AltitudeEstimator::ground_plane_ls() const {
  // Model p_i = g_i * s with s = 1/h. Weighted least squares: s = sum w g.p / sum w g.g.
  const std::size_t n = g_.size();
  std::vector<double>& weights = weights_;
  std::vector<double>& residuals = residuals_;
  weights.assign(n, 1.0);
  residuals.resize(n);
  double s = 0;
  for (int iteration = 0; iteration < 8; ++iteration) {
    double num = 0, den = 0;
    for (std::size_t i = 0; i < n; ++i) {
      num += weights[i] * g_[i].dot(p_[i]);
      den += weights[i] * g_[i].squaredNorm();
    }
    if (!(den > 0)) return std::nullopt;
    const double s_new = num / den;
    for (std::size_t i = 0; i < n; ++i) residuals[i] = (p_[i] - g_[i] * s_new).norm();
    scratch_.assign(residuals.begin(), residuals.end());
    const double mad = median_of(scratch_);
    // Tukey's biweight with c = 4.685 standard deviations (sigma ~ 1.4826 MAD).
    const double c = 4.685 * 1.4826 * std::max(mad, 1e-12);
    for (std::size_t i = 0; i < n; ++i) {
      const double u = residuals[i] / c;
      weights[i] = u < 1 ? (1 - u * u) * (1 - u * u) : 0.0;
    }
    const bool converged = std::abs(s_new - s) <= 1e-9 * std::abs(s_new);
    s = s_new;
    if (converged) break;
  }
  if (!(s > 0)) return std::nullopt;
  return 1.0 / s;
}

}  // namespace evalt
