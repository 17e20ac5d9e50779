#include "evalt/altitude/travel_direction_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

constexpr double deg = std::numbers::pi / 180;

void check(bool ok, const char* what, double value) {
  if (!ok) throw ConfigError(std::string("TravelDirectionCalibration: ") + what + ", got " + number_text(value));
}

}  // namespace

TravelDirectionCalibration::TravelDirectionCalibration(Config config) : config_(config) {
  check(std::abs(config_.angle_of_attack_deg) < 30, "angle_of_attack_deg must be within +-30",
        config_.angle_of_attack_deg);
  check(config_.angle_of_attack_sigma_deg > 0 && config_.angle_of_attack_sigma_deg <= 30,
        "angle_of_attack_sigma_deg must be in (0, 30]", config_.angle_of_attack_sigma_deg);
  check(config_.sideslip_sigma_deg > 0 && config_.sideslip_sigma_deg <= 30, "sideslip_sigma_deg must be in (0, 30]",
        config_.sideslip_sigma_deg);
  check(config_.drift_deg_per_sqrt_s >= 0 && config_.drift_deg_per_sqrt_s <= 30, "drift_deg_per_sqrt_s must be 0..30",
        config_.drift_deg_per_sqrt_s);
  check(config_.gate_sigma > 0 && config_.gate_sigma <= 100, "gate_sigma must be in (0, 100]", config_.gate_sigma);
  check(config_.max_rejections >= 1, "max_rejections must be >= 1", config_.max_rejections);
  check(config_.start_slices >= 1 && config_.start_slices <= 10'000, "start_slices must be 1..10000",
        config_.start_slices);
  start_.reserve(static_cast<std::size_t>(config_.start_slices));
  mean_deg_ = {config_.angle_of_attack_deg, 0};
  restart();
}

void TravelDirectionCalibration::restart() {
  variance_deg2_ = {std::pow(config_.angle_of_attack_sigma_deg, 2), std::pow(config_.sideslip_sigma_deg, 2)};
  rejections_ = 0;
}

Eigen::Vector2d TravelDirectionCalibration::angles_deg(const Eigen::Vector3d& d) {
  const double n = d.norm();
  return {std::atan2(d.z(), d.x()) / deg, std::asin(std::clamp(d.y() / n, -1.0, 1.0)) / deg};
}

bool TravelDirectionCalibration::update(std::int64_t t_us, const Eigen::Vector3d& direction_body, double sigma_deg) {
  if (last_t_us_ && t_us > *last_t_us_) {
    const double dt = static_cast<double>(t_us - *last_t_us_) * 1e-6;
    variance_deg2_.array() += config_.drift_deg_per_sqrt_s * config_.drift_deg_per_sqrt_s * dt;
  }
  last_t_us_ = std::max(t_us, last_t_us_.value_or(t_us));
  // A direction backwards, or unknown, is nothing to learn from.
  if (!(direction_body.x() > 0) || !direction_body.allFinite() || !(sigma_deg > 0) || !std::isfinite(sigma_deg))
    return false;
  const Eigen::Vector2d measured = angles_deg(direction_body);
  const double r = sigma_deg * sigma_deg;
  const Eigen::Vector2d innovation = measured - mean_deg_;
  const Eigen::Vector2d s = variance_deg2_.array() + r;
  const double gate = config_.gate_sigma * config_.gate_sigma;
  const bool outside = innovation(0) * innovation(0) > gate * s(0) || innovation(1) * innovation(1) > gate * s(1);
  if (!learnt_) {
    if (outside) return false;  // not even within the start's sigmas
    start_.emplace_back(measured(0), measured(1), sigma_deg);
    if (start_.size() < static_cast<std::size_t>(config_.start_slices)) return true;
    // The median of each angle; its variance that of the median of n measurements.
    const auto median = [&](int k) {
      std::vector<double> v;
      for (const Eigen::Vector3d& m : start_) v.push_back(m(k));
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
      return v[v.size() / 2];
    };
    const double n = static_cast<double>(start_.size()), typical = median(2);
    mean_deg_ = {median(0), median(1)};
    variance_deg2_.setConstant(1.5708 * typical * typical / n);  // pi / 2: a median's efficiency
    slices_ = static_cast<int>(start_.size());
    learnt_ = true;
    return true;
  }
  if (outside) {
    if (++rejections_ >= config_.max_rejections) {
      const int learnt_from = slices_;
      restart();
      slices_ = learnt_from;
    }
    return false;
  }
  const Eigen::Vector2d gain = variance_deg2_.array() / s.array();
  mean_deg_ += gain.cwiseProduct(innovation);
  variance_deg2_ = (Eigen::Vector2d::Ones() - gain).cwiseProduct(variance_deg2_);
  rejections_ = 0;
  ++slices_;
  learnt_ = true;
  return true;
}

Eigen::Vector3d TravelDirectionCalibration::direction_body() const {
  const double a = mean_deg_(0) * deg, b = mean_deg_(1) * deg;
  return {std::cos(a) * std::cos(b), std::sin(b), std::sin(a) * std::cos(b)};
}

double TravelDirectionCalibration::sigma_deg() const { return std::sqrt(variance_deg2_.maxCoeff()); }

TravelDirectionEstimate TravelDirectionCalibration::estimate() const {
  return {mean_deg_(0), mean_deg_(1), std::sqrt(variance_deg2_(0)), std::sqrt(variance_deg2_(1)), slices_};
}

}  // namespace evalt
