#include "evalt/sim/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include <Eigen/Geometry>

#include "evalt/core/enum_names.hpp"
#include "evalt/core/error.hpp"
#include "sim/quad_path.hpp"

namespace evalt::sim {
namespace {

constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;
constexpr double gravity = 9.81;

Eigen::Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

/// The attitude of a turn that keeps the body's pitch, at heading, flight path and bank `q`,
/// blended `k` of the way to the coordinated one (`air`: the sideslip and angle of attack
/// after the bank).
Eigen::Matrix3d blended_attitude(const Eigen::Vector3d& q, double alpha, double beta, const Eigen::Matrix3d& air,
                                 double k) {
  const Eigen::Matrix3d level_pitch = Rz(q[0] - beta) * Ry(q[1] + alpha) * Rx(q[2]);
  if (k == 0) return level_pitch;
  const Eigen::AngleAxisd to_coordinated(level_pitch.transpose() * (Rz(q[0]) * Ry(q[1]) * Rx(q[2]) * air));
  return level_pitch * Eigen::AngleAxisd(k * to_coordinated.angle(), to_coordinated.axis()).toRotationMatrix();
}

}  // namespace

constexpr EnumName<Scenario> scenario_names[] = {
    {Scenario::mission, "mission"}, {Scenario::cruise, "cruise"},     {Scenario::turn, "turn"},
    {Scenario::landing, "landing"}, {Scenario::rotation, "rotation"}, {Scenario::quad, "quad"},
    {Scenario::s_turn, "s-turn"},
};

Scenario parse_scenario(std::string_view name) { return parse_enum(scenario_names, name, "scenario"); }

std::string_view to_string(Scenario s) noexcept { return enum_name(scenario_names, s); }

SmoothProfile::SmoothProfile(std::vector<Key> keys) : keys_(std::move(keys)) {
  for (std::size_t i = 1; i < keys_.size(); ++i) {
    if (!(keys_[i].t > keys_[i - 1].t)) throw ConfigError("SmoothProfile: key times must increase");
  }
}

void SmoothProfile::eval(double t, double& v, double& dv, double& ddv) const {
  dv = ddv = 0;
  if (keys_.empty()) {
    v = 0;
    return;
  }
  if (t <= keys_.front().t) {
    v = keys_.front().value;
    return;
  }
  if (t >= keys_.back().t) {
    v = keys_.back().value;
    return;
  }
  const auto it = std::upper_bound(keys_.begin(), keys_.end(), t, [](double x, const Key& k) { return x < k.t; });
  const Key& b = *it;
  const Key& a = *std::prev(it);
  const double T = b.t - a.t, u = (t - a.t) / T, d = b.value - a.value;
  // Quintic smoothstep: s(0) = 0, s(1) = 1, s' and s'' vanish at both ends.
  const double s = u * u * u * (10 + u * (-15 + 6 * u));
  const double s1 = 30 * u * u * (1 - u) * (1 - u);
  const double s2 = 60 * u * (1 - u) * (1 - 2 * u);
  v = a.value + d * s;
  dv = d * s1 / T;
  ddv = d * s2 / (T * T);
}

double SmoothProfile::operator()(double t) const {
  double v, dv, ddv;
  eval(t, v, dv, ddv);
  return v;
}

double scenario_length_s(Scenario s) noexcept {
  switch (s) {
    case Scenario::mission:
      return 100;
    case Scenario::landing:
      return 25;
    case Scenario::cruise:
      return 20;
    case Scenario::turn:
    case Scenario::s_turn:
      return 30;
    case Scenario::rotation:
      return 10;
    case Scenario::quad:
      return quad::length_s;
  }
  return 0;
}

Trajectory::Trajectory(Config config) : config_(config) {
  switch (config_.scenario) {
    case Scenario::mission:
      // Thesis 5.1: descend 20 -> 15 m, climb back, turn with up to 30 degrees of bank to line
      // up, then the approach to touchdown (camera 0.5 m above the ground).
      altitude_ = SmoothProfile({{0, 20}, {8, 20}, {20, 15}, {26, 15}, {38, 20}, {72, 20}, {97, 0.5}, {100, 0.5}});
      airspeed_ = SmoothProfile({{0, 15}, {60, 15}, {72, 13.5}, {97, 11.5}, {100, 11.5}});
      bank_ = SmoothProfile({{0, 0}, {44, 0}, {48, 30 * deg}, {55, 30 * deg}, {59, 0}, {100, 0}});
      phases_ = {{8, "cruise"},  {20, "descent"}, {26, "cruise"}, {38, "climb"},
                 {44, "cruise"}, {59, "turn"},    {72, "cruise"}, {100.0 + 1e9, "landing"}};
      break;
    case Scenario::landing:
      altitude_ = SmoothProfile({{0, 20}, {25, 0.5}, {28, 0.5}});
      airspeed_ = SmoothProfile({{0, 13.5}, {25, 11.5}});
      phases_ = {{1e9, "landing"}};
      break;
    case Scenario::cruise:
      altitude_ = SmoothProfile({{0, 20}});
      airspeed_ = SmoothProfile({{0, 15}});
      phases_ = {{1e9, "cruise"}};
      break;
    case Scenario::turn:
      altitude_ = SmoothProfile({{0, 20}});
      airspeed_ = SmoothProfile({{0, 15}});
      bank_ = SmoothProfile({{0, 0}, {1, 0}, {5, 40 * deg}});
      phases_ = {{1, "cruise"}, {1e9, "turn"}};
      break;
    case Scenario::s_turn:
      // Banks of both signs held for 5 s each: a bias that follows the bank changes sign with it.
      altitude_ = SmoothProfile({{0, 18}});
      airspeed_ = SmoothProfile({{0, 16}});
      bank_ = SmoothProfile(
          {{0, 0}, {5, 0}, {8, 35 * deg}, {13, 35 * deg}, {16, 0}, {18, 0}, {21, -45 * deg}, {26, -45 * deg}, {29, 0}});
      phases_ = {{5, "cruise"}, {16, "turn"}, {18, "cruise"}, {29, "turn"}, {1e9, "cruise"}};
      break;
    case Scenario::rotation:
      altitude_ = SmoothProfile({{0, 3}});
      phases_ = {{1e9, "static"}};
      break;
    case Scenario::quad:
      break;  // its path is in closed form (quad_path.cpp)
  }
  const double natural = scenario_length_s(config_.scenario);
  start_ = config_.start_s;
  if (!(start_ >= 0 && start_ < 3600)) throw ConfigError("Trajectory: start must be in [0, 3600) s");
  if (config_.duration_s <= 0 && !(start_ < natural)) {
    throw ConfigError("Trajectory: the start (" + std::to_string(start_) + " s) is past the scenario's end (" +
                      std::to_string(natural) + " s)");
  }
  duration_ = config_.duration_s > 0 ? config_.duration_s : natural - start_;
  if (!(duration_ > 0 && start_ + duration_ < 3600))
    throw ConfigError("Trajectory: start + duration must be in (0, 3600) s");
  if (!(std::abs(config_.angle_of_attack_deg) < 20))
    throw ConfigError("Trajectory: |angle_of_attack_deg| must be < 20");
  if (!(std::abs(config_.sideslip_deg) < 20)) throw ConfigError("Trajectory: |sideslip_deg| must be < 20");
  if (!(config_.turn_coordination >= 0 && config_.turn_coordination <= 1))
    throw ConfigError("Trajectory: turn_coordination must be in [0, 1]");
  if (!(config_.gust_mps >= 0 && config_.gust_mps <= 20)) throw ConfigError("Trajectory: gust_mps must be in [0, 20]");
  if (config_.gust_mps > 0) {
    // Log-spaced tones, each with the spectrum's power over its band: 1 / (1 + (omega T)^2),
    // T = L / V (MIL-F-8785C's longitudinal Dryden shape, its other factors folded into the
    // normalisation to the asked root-mean-square).
    constexpr int tones = 24;
    constexpr double f_lo = 0.01, f_hi = 5, T = 100.0 / 15.0;
    std::mt19937_64 rng(config_.gust_seed ^ 0x9e3779b97f4a7c15ULL);
    std::uniform_real_distribution<double> phase(0, 2 * pi);
    double power = 0;
    for (int k = 0; k < tones; ++k) {
      const double ratio = std::pow(f_hi / f_lo, 1.0 / tones);
      const double f = f_lo * std::pow(ratio, k + 0.5), band = f * (std::sqrt(ratio) - 1 / std::sqrt(ratio));
      const double omega = 2 * pi * f, p = band / (1 + omega * omega * T * T);
      const double phase_n = phase(rng), phase_e = phase(rng);
      gust_.push_back({omega, p, phase_n, phase_e});
      power += p;
    }
    // A sine of amplitude a has a mean square of a^2 / 2.
    for (GustTone& g : gust_) g.amplitude = config_.gust_mps * std::sqrt(2 * g.amplitude / power);
  }

  if (config_.scenario == Scenario::quad) return;
  // Integrate heading and horizontal position at 1 kHz (trapezoid): smooth inputs, so the
  // interpolation error between samples is far below a millimetre.
  const std::size_t n = static_cast<std::size_t>(std::ceil((start_ + duration_) / table_dt)) + 2;
  table_.resize(n);
  double x = 0, y = 0, heading = 0;
  Eigen::Vector2d v_prev(0, 0);
  double heading_rate_prev = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * table_dt;
    double V = 0, dV = 0, ddV = 0, h, dh, ddh, mu, dmu, ddmu;
    airspeed_.eval(t, V, dV, ddV);
    altitude_.eval(t, h, dh, ddh);
    bank_.eval(t, mu, dmu, ddmu);
    const double heading_rate = V > 1 ? gravity * std::tan(mu) / V : 0.0;
    if (i > 0) heading += 0.5 * (heading_rate + heading_rate_prev) * table_dt;
    const double gamma = V > 1 ? std::asin(std::clamp(dh / V, -0.9, 0.9)) : 0.0;
    const Eigen::Vector2d v = Eigen::Vector2d(V * std::cos(gamma) * std::cos(heading) + config_.wind_ned.x(),
                                              V * std::cos(gamma) * std::sin(heading) + config_.wind_ned.y()) +
                              gust(t);
    if (i > 0) {
      x += 0.5 * (v.x() + v_prev.x()) * table_dt;
      y += 0.5 * (v.y() + v_prev.y()) * table_dt;
    }
    table_[i] = {x, y, heading};
    v_prev = v;
    heading_rate_prev = heading_rate;
  }
}

Eigen::Vector2d Trajectory::gust(double t) const {
  Eigen::Vector2d g(0, 0);
  for (const GustTone& tone : gust_) {
    g.x() += tone.amplitude * std::sin(tone.omega * t + tone.phase_n);
    g.y() += tone.amplitude * std::sin(tone.omega * t + tone.phase_e);
  }
  return g;
}

Eigen::Vector2d Trajectory::gust_rate(double t) const {
  Eigen::Vector2d g(0, 0);
  for (const GustTone& tone : gust_) {
    g.x() += tone.amplitude * tone.omega * std::cos(tone.omega * t + tone.phase_n);
    g.y() += tone.amplitude * tone.omega * std::cos(tone.omega * t + tone.phase_e);
  }
  return g;
}

FlightState Trajectory::quad_state(double t_flight) const {
  FlightState s;
  s.t = t_flight;
  const double t = start_ + t_flight;  // scenario time
  const quad::PathPoint p = quad::path(t);
  const quad::Attitude a = quad::attitude(p);
  s.position = p.position;
  s.velocity = p.velocity;
  s.acceleration = p.acceleration;
  s.R_world_body = a.R_world_body;
  s.rate_body = a.rate_body;
  Eigen::Vector3d wind = config_.wind_ned;
  wind.head<2>() += gust(t);
  s.airspeed = (p.velocity - wind).norm();
  s.altitude = -p.position.z();
  s.phase = quad::phase(t);
  euler_angles(s);
  air_angles(s);
  return s;
}

FlightState Trajectory::state(double t_flight) const {
  t_flight = std::clamp(t_flight, 0.0, duration_);
  if (config_.scenario == Scenario::quad) return quad_state(t_flight);
  FlightState s;
  s.t = t_flight;
  const double t = start_ + t_flight;  // scenario time
  double V, dV, ddV, h, dh, ddh, mu, dmu, ddmu;
  airspeed_.eval(t, V, dV, ddV);
  altitude_.eval(t, h, dh, ddh);
  bank_.eval(t, mu, dmu, ddmu);
  const double u = t / table_dt;
  const auto i = std::min(static_cast<std::size_t>(u), table_.size() - 2);
  const double f = u - static_cast<double>(i);
  const Sample& a = table_[i];
  const Sample& b = table_[i + 1];
  const double heading = a.heading + f * (b.heading - a.heading);
  s.altitude = h;
  s.airspeed = V;
  for (const Phase& p : phases_) {
    if (t < p.t_end) {
      s.phase = p.name;
      break;
    }
  }

  if (config_.scenario == Scenario::rotation) {
    // Yaw +-60 degrees, sinusoidal, peak rate 150 deg/s; pitch and roll level.
    const double A = 60 * deg, w = 150 * deg / A;
    const double yaw = A * std::sin(w * t), yaw_rate = A * w * std::cos(w * t);
    s.position = Eigen::Vector3d(0, 0, -h);
    s.R_world_body = Rz(yaw);
    s.rate_body = Eigen::Vector3d(0, 0, yaw_rate);
    s.yaw = yaw;
    return s;
  }

  const double alpha = config_.angle_of_attack_deg * deg;
  const double heading_rate = V > 1 ? gravity * std::tan(mu) / V : 0.0;
  const double ratio = V > 1 ? std::clamp(dh / V, -0.9, 0.9) : 0.0;
  const double gamma = std::asin(ratio);
  // d/dt asin(h'/V) = (h'' V - h' V') / (V^2 cos gamma)
  const double gamma_rate = V > 1 ? (ddh * V - dh * dV) / (V * V * std::cos(gamma)) : 0.0;

  // NED flight-path angle is a pitch-up rotation: Ry(+gamma) raises the nose.
  const double beta = config_.sideslip_deg * deg, k = config_.turn_coordination;
  // Without a sideslip the product is left out, so that the default flights stay bit for bit.
  const Eigen::Matrix3d D = beta == 0 ? Ry(alpha) : Eigen::Matrix3d(Rz(-beta) * Ry(alpha));
  if (k == 1) {
    const Eigen::Matrix3d A = Rz(heading), B = Ry(gamma), C = Rx(mu);
    s.R_world_body = A * B * C * D;
    // omega_body = D^T C^T B^T (psi' z) + D^T C^T (gamma' y) + D^T (mu' x); D is constant.
    s.rate_body = D.transpose() * C.transpose() * B.transpose() * Eigen::Vector3d(0, 0, heading_rate) +
                  D.transpose() * C.transpose() * Eigen::Vector3d(0, gamma_rate, 0) +
                  D.transpose() * Eigen::Vector3d(dmu, 0, 0);
  } else if (k == 0) {
    const Eigen::Matrix3d B = Ry(gamma + alpha), C = Rx(mu);
    s.R_world_body = blended_attitude({heading, gamma, mu}, alpha, beta, D, 0);
    s.rate_body = C.transpose() * B.transpose() * Eigen::Vector3d(0, 0, heading_rate) +
                  C.transpose() * Eigen::Vector3d(0, gamma_rate, 0) + Eigen::Vector3d(dmu, 0, 0);
  } else {
    // The slerp's derivative has no short closed form. The rate depends only on the angles and
    // their rates, so differencing along those rates is exact up to O(h^2).
    const Eigen::Vector3d q(heading, gamma, mu), q_rate(heading_rate, gamma_rate, dmu);
    constexpr double h = 1e-4;
    s.R_world_body = blended_attitude(q, alpha, beta, D, k);
    const Eigen::AngleAxisd step(blended_attitude(q - h * q_rate, alpha, beta, D, k).transpose() *
                                 blended_attitude(q + h * q_rate, alpha, beta, D, k));
    s.rate_body = step.angle() / (2 * h) * step.axis();
  }
  s.position = Eigen::Vector3d(a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), -h);
  s.velocity = Eigen::Vector3d(V * std::cos(gamma) * std::cos(heading), V * std::cos(gamma) * std::sin(heading),
                               -V * std::sin(gamma)) +
               config_.wind_ned;
  s.velocity.head<2>() += gust(t);
  // d/dt of V cos(gamma) (cos, sin)(heading), -V sin(gamma), by the product rule.
  const double cg = std::cos(gamma), sg = std::sin(gamma), ch = std::cos(heading), sh = std::sin(heading);
  s.acceleration = dV * Eigen::Vector3d(cg * ch, cg * sh, -sg) +
                   V * gamma_rate * Eigen::Vector3d(-sg * ch, -sg * sh, -cg) +
                   V * cg * heading_rate * Eigen::Vector3d(-sh, ch, 0);
  s.acceleration.head<2>() += gust_rate(t);
  euler_angles(s);
  air_angles(s);
  return s;
}

void Trajectory::euler_angles(FlightState& s) {
  const Eigen::Matrix3d& R = s.R_world_body;
  s.pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  s.roll = std::atan2(R(2, 1), R(2, 2));
  s.yaw = std::atan2(R(1, 0), R(0, 0));
}

void Trajectory::air_angles(FlightState& s) const {
  Eigen::Vector3d wind = config_.wind_ned;
  wind.head<2>() += gust(start_ + s.t);
  const Eigen::Vector3d v = s.R_world_body.transpose() * (s.velocity - wind);
  if (v.norm() < 0.1) return;
  s.angle_of_attack = std::atan2(v.z(), v.x());
  s.sideslip = std::asin(std::clamp(v.y() / v.norm(), -1.0, 1.0));
}

Eigen::Matrix3d R_zup_ned() { return Eigen::Vector3d(1, -1, -1).asDiagonal(); }

PoseSample zup_pose(const FlightState& s, std::int64_t t_us) {
  const Eigen::Vector3d p = R_zup_ned() * s.position;
  Eigen::Quaterniond q(R_zup_ned() * s.R_world_body);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return {t_us, p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()};
}

}  // namespace evalt::sim
