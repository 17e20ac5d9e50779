#include "evalt/altitude/altitude_filter.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "evalt/core/enum_names.hpp"
#include "evalt/core/error.hpp"

namespace evalt {

constexpr EnumName<AltitudeFilterMode> filter_mode_names[] = {
    {AltitudeFilterMode::low_pass, "low-pass"},
    {AltitudeFilterMode::kalman, "kalman"},
    {AltitudeFilterMode::robust, "robust"},
};

AltitudeFilterMode parse_altitude_filter_mode(std::string_view name) {
  return parse_enum(filter_mode_names, name, "altitude filter");
}

std::string_view to_string(AltitudeFilterMode mode) noexcept { return enum_name(filter_mode_names, mode); }

AltitudeFilter::AltitudeFilter(Config config) : config_(config) {
  const auto fail = [](const std::string& what, double v) {
    throw ConfigError("AltitudeFilter: " + what + ", got " + number_text(v));
  };
  if (!(config_.gain_per_s > 0 && config_.gain_per_s < 1e3))
    fail("gain_per_s must be in (0, 1000)", config_.gain_per_s);
  if (!(config_.acceleration_noise > 0 && config_.acceleration_noise < 1e3)) {
    fail("acceleration_noise must be in (0, 1000)", config_.acceleration_noise);
  }
  if (!(config_.relative_noise > 0 && config_.relative_noise < 10)) {
    fail("relative_noise must be in (0, 10)", config_.relative_noise);
  }
  if (!(config_.max_hold_ms > 0 && config_.max_hold_ms <= 1e7))
    fail("max_hold_ms must be in (0, 1e7]", config_.max_hold_ms);
  if (!(config_.gate_sigma > 0 && config_.gate_sigma < 1e3))
    fail("gate_sigma must be in (0, 1000)", config_.gate_sigma);
  if (!(config_.huber_sigma > 0 && config_.huber_sigma <= config_.gate_sigma)) {
    fail("huber_sigma must be in (0, gate_sigma]", config_.huber_sigma);
  }
  if (config_.max_rejections < 1 || config_.max_rejections > 1000) {
    fail("max_rejections must be 1..1000", config_.max_rejections);
  }
  if (!(config_.agreement_sigma > 0 && config_.agreement_sigma < 1e3)) {
    fail("agreement_sigma must be in (0, 1000)", config_.agreement_sigma);
  }
  if (!(config_.max_flight_path_deg > 0 && config_.max_flight_path_deg <= 90)) {
    fail("max_flight_path_deg must be in (0, 90]", config_.max_flight_path_deg);
  }
  if (!(config_.shared_relative_sigma >= 0 && config_.shared_relative_sigma <= 1)) {
    fail("shared_relative_sigma must be 0..1", config_.shared_relative_sigma);
  }
  if (config_.consistency_window < 11 || config_.consistency_window > 100000) {
    fail("consistency_window must be 11..100000", config_.consistency_window);
  }
  if (!(config_.max_sigma_inflation >= 1 && config_.max_sigma_inflation <= 1e3)) {
    fail("max_sigma_inflation must be in [1, 1000]", config_.max_sigma_inflation);
  }
  if (!(config_.startup_sigma_inflation >= 1 && config_.startup_sigma_inflation <= config_.max_sigma_inflation)) {
    fail("startup_sigma_inflation must be in [1, max_sigma_inflation]", config_.startup_sigma_inflation);
  }
  if (!(config_.terrain_slope_sigma >= 0 && config_.terrain_slope_sigma <= 1)) {
    fail("terrain_slope_sigma must be 0..1", config_.terrain_slope_sigma);
  }
  if (config_.consistency_lags < 0 || config_.consistency_lags > (config_.consistency_window - 1) / 2) {
    fail("consistency_lags must be 0..(consistency_window - 1) / 2", config_.consistency_lags);
  }
  innovations_.reserve(static_cast<std::size_t>(config_.consistency_window));
  squares_.reserve(static_cast<std::size_t>(config_.consistency_window));
}

void AltitudeFilter::reset() noexcept {
  started_ = false;
  model_sigma_ = 0;
  rejections_ = 0;
  candidates_.clear();
  innovations_.clear();
  next_innovation_ = 0;
  consistency_ = {};
}

double AltitudeFilter::clamped_model_sigma(double relative) noexcept {
  return std::isfinite(relative) ? std::clamp(relative, 0.0, 0.999) : 0.999;
}

std::size_t AltitudeFilter::min_innovations() const noexcept {
  return std::max<std::size_t>(10, 2 * static_cast<std::size_t>(config_.consistency_lags) + 1);
}

void AltitudeFilter::record_consistency(double normalised) {
  // Finite whatever came in: one NaN would spoil the median for a whole window.
  normalised = std::isnan(normalised) ? 1e6 : std::clamp(normalised, -1e6, 1e6);
  if (innovations_.size() < static_cast<std::size_t>(config_.consistency_window)) {
    innovations_.push_back(normalised);
  } else {
    innovations_[next_innovation_] = normalised;
    next_innovation_ = (next_innovation_ + 1) % innovations_.size();
  }
}

AltitudeFilter::Consistency AltitudeFilter::measure_consistency() {
  const std::size_t n = innovations_.size();
  const std::size_t lags = static_cast<std::size_t>(config_.consistency_lags);
  if (n < min_innovations()) return {};  // too few to say anything
  // Trusted more as they come, wholly from half a window on.
  const double weight = std::min(1.0, 2.0 * static_cast<double>(n) / config_.consistency_window);
  // The scatter's scale from the median of the squares (a chi-square(1)'s median is 0.4549),
  // not their mean: a robust filter's rejected outliers must not widen the gate that rejects
  // them, or a wrong track would be let in as its evidence grows.
  squares_.resize(n);
  for (std::size_t i = 0; i < n; ++i) squares_[i] = innovations_[i] * innovations_[i];
  const auto middle = squares_.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(squares_.begin(), middle, squares_.end());
  const double scale2 = *middle / 0.4549;
  // No scatter at all (estimates equal to the last digit): as consistent as can be.
  if (!(scale2 > 0)) return {1, weight};
  // Errors that consecutive slices share (a texture the tracker half-follows for a second) make
  // the innovations correlated, and averaging them gains less than the filter counts on: the
  // variance of a mean of correlated values is 1 + 2 sum(rho_k) times the white one's. The
  // correlations from the innovations cut at the gate of that scale, for the same reason.
  const double cap = config_.gate_sigma * std::sqrt(scale2);
  const auto at = [&](std::size_t i) {  // oldest first
    return std::clamp(innovations_[(next_innovation_ + i) % n], -cap, cap);
  };
  double power = 0;
  for (std::size_t i = 0; i < n; ++i) power += at(i) * at(i);
  double correlation = 0;
  for (std::size_t k = 1; k <= lags; ++k) {
    double sum = 0;
    for (std::size_t i = 0; i + k < n; ++i) sum += at(i) * at(i + k);
    correlation += sum / power;
  }
  // Estimates that scatter less than they claim offset their correlation: what counts is the
  // variance of their average against the one the filter assumes.
  return {std::max(scale2 * std::max(1 + 2 * correlation, 1.0), 1.0), weight};
}

double AltitudeFilter::sigma_inflation(double assumed) const noexcept {
  // What the innovations say, blended with an assumption until they are trusted wholly.
  const Consistency& c = consistency_;
  const double blended = c.weight * c.variance + (1 - c.weight) * assumed * assumed;
  return std::clamp(std::sqrt(blended), 1.0, config_.max_sigma_inflation);
}

FilteredAltitude AltitudeFilter::update(std::int64_t t_us, std::optional<double> raw, double raw_sigma_m,
                                        double speed_mps, double shared_model_sigma, std::optional<VerticalRate> rate) {
  // An altitude outside 1 mm .. 1000 km is no estimate, and time never runs back.
  if (raw && !(*raw >= 1e-3 && *raw <= 1e6)) raw.reset();
  if (started_) t_us = std::max(t_us, last_t_);
  if (!(speed_mps > 0 && speed_mps < 1e4)) speed_mps = 0;
  // Held too long: no altitude until the filter starts again.
  if (started_ && t_us - last_accepted_t_ > hold_us()) started_ = false;
  if (config_.mode == AltitudeFilterMode::robust)
    return update_robust(t_us, raw, raw_sigma_m, speed_mps, shared_model_sigma, rate);
  FilteredAltitude out;
  if (!started_) {
    if (!raw) return out;
    started_ = true;
    last_t_ = last_accepted_t_ = t_us;
    h_ = *raw;
    rate_ = 0;
    const double r = config_.relative_noise * *raw;
    p00_ = r * r;
    p01_ = 0;
    p11_ = 4.0;  // (2 m/s)^2: the descent rate is unknown at first
    out.altitude_m = h_;
    if (config_.mode == AltitudeFilterMode::kalman) out.sigma_m = r;
    out.state = AltitudeState::fresh;
    return out;
  }
  out.state = raw ? AltitudeState::fresh : AltitudeState::held;
  if (raw) last_accepted_t_ = t_us;
  if (config_.mode == AltitudeFilterMode::low_pass) {
    if (raw) {
      // dt is the time since the last measurement (thesis 4.5.2), a held slice included.
      const double dt = std::max(0.0, static_cast<double>(t_us - last_t_) * 1e-6);
      last_t_ = t_us;
      // K dt above 1 (a long gap) would overshoot: the step is capped at the measurement.
      h_ += std::min(1.0, config_.gain_per_s * dt) * (*raw - h_);
    }
    out.altitude_m = h_;
    return out;
  }

  predict(t_us, config_.acceleration_noise * config_.acceleration_noise);
  if (raw) {
    const double sigma = config_.relative_noise * std::max(std::abs(*raw), 0.1);
    correct(*raw - h_, sigma * sigma);
  }
  out.altitude_m = h_;
  out.sigma_m = std::sqrt(std::max(p00_, 0.0));
  out.vertical_rate_mps = rate_;
  return out;
}

void AltitudeFilter::predict(std::int64_t t_us, double q) {
  // Constant rate to this slice; white acceleration noise of density q.
  const double dt = std::max(0.0, static_cast<double>(t_us - last_t_) * 1e-6);
  last_t_ = t_us;
  h_ += rate_ * dt;
  const double dt2 = dt * dt, dt3 = dt2 * dt, dt4 = dt3 * dt;
  const double n00 = p00_ + 2 * dt * p01_ + dt2 * p11_ + q * dt4 / 4;
  const double n01 = p01_ + dt * p11_ + q * dt3 / 2;
  p11_ += q * dt2;
  p00_ = n00;
  p01_ = n01;
}

bool AltitudeFilter::correct_rate(const VerticalRate& rate) {
  const double slope = config_.terrain_slope_sigma * rate.horizontal_speed_mps;
  const double variance = rate.sigma_mps * rate.sigma_mps + slope * slope;
  if (!(variance > 0)) return false;  // a rate known exactly is not one
  const double s = p11_ + variance;
  const double innovation = rate.mps - rate_;
  // A rate far from what the altitudes imply (a vertical gust the air data miss, a slope) is
  // not believed over them.
  if (!(innovation * innovation <= config_.gate_sigma * config_.gate_sigma * s)) return false;
  const double k0 = p01_ / s, k1 = p11_ / s;
  h_ += k0 * innovation;
  rate_ += k1 * innovation;
  const double p01 = p01_, p11 = p11_;
  p00_ -= k0 * p01;
  p01_ -= k0 * p11;
  p11_ -= k1 * p11;
  return true;
}

void AltitudeFilter::correct(double innovation, double variance) {
  const double s = p00_ + variance;
  const double k0 = p00_ / s, k1 = p01_ / s;
  h_ += k0 * innovation;
  rate_ += k1 * innovation;
  const double p00 = p00_, p01 = p01_;
  p00_ = (1 - k0) * p00;
  p01_ = (1 - k0) * p01;
  p11_ -= k1 * p01;
}

std::int64_t AltitudeFilter::hold_us() const noexcept { return static_cast<std::int64_t>(config_.max_hold_ms * 1e3); }

void AltitudeFilter::stay_above_ground() noexcept {
  if (h_ >= min_altitude_m) return;
  h_ = min_altitude_m;
  rate_ = std::max(rate_, 0.0);  // on the floor: not still descending
}

double AltitudeFilter::max_climb_mps(double speed_mps) const {
  return speed_mps * std::sin(config_.max_flight_path_deg * std::numbers::pi / 180);
}

bool AltitudeFilter::start_from_agreement(std::int64_t t_us, double z, double variance, double speed_mps) {
  // The newest estimate against each recent one: do they see the same ground, allowing for
  // what the altitude may have done in between?
  const double max_climb = speed_mps > 0 ? max_climb_mps(speed_mps) : 5.0;  // m/s, without an airspeed
  for (auto c = candidates_.rbegin(); c != candidates_.rend(); ++c) {
    const double dt = static_cast<double>(t_us - c->t_us) * 1e-6;
    const double drift = max_climb * dt / std::exp(z);  // in ln h (dh / h)
    const double k = config_.agreement_sigma;
    if (std::abs(z - c->z) <= k * std::sqrt(variance + c->variance) + drift) {
      // Start from the two combined (in ln h, weighted by their variances); the vertical rate
      // is unknown within what the airframe can do.
      const double w = c->variance / (variance + c->variance);
      h_ = std::max(std::exp(w * z + (1 - w) * c->z), min_altitude_m);
      p00_ = h_ * h_ * variance * c->variance / (variance + c->variance);
      rate_ = 0;
      p01_ = 0;
      p11_ = max_climb * max_climb;
      started_ = true;
      rejections_ = 0;
      last_t_ = last_accepted_t_ = t_us;
      candidates_.clear();
      return true;
    }
  }
  return false;
}

FilteredAltitude AltitudeFilter::update_robust(std::int64_t t_us, std::optional<double> raw, double raw_sigma_m,
                                               double speed_mps, double shared_model_sigma,
                                               std::optional<VerticalRate> rate) {
  FilteredAltitude out;
  if (rate && !(std::abs(rate->mps) < 1e4 && rate->sigma_mps >= 0 && rate->sigma_mps < 1e4 &&
                rate->horizontal_speed_mps >= 0 && rate->horizontal_speed_mps < 1e4)) {
    rate.reset();
  }
  if (!config_.use_vertical_rate) rate.reset();
  double z = 0, variance = 0;
  if (raw) {
    z = std::log(*raw);
    const double relative = raw_sigma_m > 0 && std::isfinite(raw_sigma_m) ? raw_sigma_m / *raw : config_.relative_noise;
    // An estimate that claims no better than 50 % is no evidence.
    if (relative > 0.5) raw.reset();
    const double r = std::max(relative, 1e-4);
    variance = r * r;
  }
  if (raw) model_sigma_ = clamped_model_sigma(shared_model_sigma);
  bool accepted = false;
  if (started_) {
    predict(t_us, config_.acceleration_noise * config_.acceleration_noise);
    stay_above_ground();  // a prediction through the ground (a long hold in a descent)
    if (raw) {
      // The estimate is ln h with a constant variance: linearised, an altitude h_ e^(z - ln h_)
      // with variance (h_ sigma)^2, the innovation taken in ln h.
      const double innovation = z - std::log(h_);
      const double relative_p = p00_ / (h_ * h_);
      // Judged by the sigmas the consistency check found, not the ones claimed. Take estimates
      // that scatter three times wider than they claim: a gate at three claimed sigmas rejects
      // the far side of the scatter and keeps the near one, so the filter stays wherever it is
      // (a landing over a photograph held 27 % high, its estimates around 12 %).
      const double claimed_sigma = std::sqrt(relative_p + variance);
      // What the innovations say, not the start's assumption: with it the gate let a bad
      // start's estimates in (a landing to 2 m, 20.6 -> 23.9 %).
      // (consistency_ holds the innovations up to the last estimate: measured once a slice.)
      const double normalised = std::abs(innovation) / (claimed_sigma * sigma_inflation(1.0));
      record_consistency(innovation / claimed_sigma);
      if (!(normalised <= config_.gate_sigma)) {
        out.rejected = true;
        ++rejections_;
      } else {
        // Huber: full weight within huber_sigma, then a variance growing with the innovation.
        const double weighted =
            normalised > config_.huber_sigma ? variance * normalised / config_.huber_sigma : variance;
        // Linearised in metres, but applied as a factor (h_ e^(k0 innovation)): a large
        // downward correction (a prediction far less certain than the estimate) would
        // otherwise cross zero. The innovation in metres that moves h_ by that factor moves
        // the rate consistently.
        const double r = weighted * h_ * h_;
        const double k0 = p00_ / (p00_ + r);
        correct(k0 > 1e-12 ? h_ * std::expm1(k0 * innovation) / k0 : innovation * h_, r);
        stay_above_ground();
        // Rejections decay rather than reset: a wrong track that a few estimates still agree
        // with must not outlast the many that do not.
        rejections_ = std::max(0, rejections_ - 1);
        accepted = true;
        last_accepted_t_ = t_us;
      }
    }
    // The altitudes set the rate where they come. A slice without one predicts, and there the
    // velocity's rate keeps the prediction from running on with a rate that a biased run of
    // them left. Taken on every slice, it held the filter to the mean of such a run instead;
    // taken also where an estimate was rejected, it slowed the filter's way back from a start
    // 30 % high.
    if (rate && !raw) {
      out.rate_used = correct_rate(*rate);
      stay_above_ground();
    }
    if (speed_mps > 0) rate_ = std::clamp(rate_, -max_climb_mps(speed_mps), max_climb_mps(speed_mps));
    // Too many rejections: the estimates agree on something else, so start again from them.
    if (rejections_ >= config_.max_rejections) {
      started_ = false;
      rejections_ = 0;
    }
  }
  if (raw && !accepted) {
    // Only estimates from within the hold count toward a start: a rejected run, or the
    // estimates before the first start.
    std::erase_if(candidates_, [&](const Candidate& c) { return t_us - c.t_us > hold_us(); });
    if (!started_) {
      accepted = start_from_agreement(t_us, z, variance, speed_mps);
      if (accepted) out.rejected = false;  // the estimate that ended a rejected run starts it again
    }
    if (!accepted) {
      if (candidates_.size() >= 8) candidates_.erase(candidates_.begin());
      candidates_.push_back({t_us, z, variance});
    }
  }
  // Before a start too: the estimates' own sigmas are widened by it.
  consistency_ = measure_consistency();
  out.sigma_inflation = sigma_inflation(config_.startup_sigma_inflation);
  if (!started_) return out;
  out.state = accepted ? AltitudeState::fresh : AltitudeState::held;
  out.altitude_m = h_;
  // The floor stands for what the estimator does not model, the tracker's bias on this ground
  // among it. Estimates that scatter wider than they claim share more than its 1 % too (a
  // cruise over a sparse lawn: within 2 sigma 78 % -> 89 %).
  const double floor = config_.shared_relative_sigma * out.sigma_inflation;
  const double shared = h_ * std::hypot(floor, model_sigma_);
  const double own = out.sigma_inflation * out.sigma_inflation * std::max(p00_, 0.0);
  out.sigma_m = std::sqrt(own + shared * shared);
  out.vertical_rate_mps = rate_;
  return out;
}

}  // namespace evalt
