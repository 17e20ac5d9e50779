#pragma once
// Gyro logs of a manoeuvring airframe on a recorder's clock, for the clock-alignment tests.

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "evalt/core/samples.hpp"

namespace evalt::test {

/// Turbulence and control: 24 incommensurate tones per axis between 2 and 25 Hz. Without such
/// content the correlation peak is a few hundred ms wide and noise moves it by a millisecond.
struct Turbulence {
  std::array<double, 72> hz{}, phase{};
  Turbulence() {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> f(2, 25), p(0, 2 * M_PI);
    for (std::size_t i = 0; i < hz.size(); ++i) hz[i] = f(rng), phase[i] = p(rng);
  }
  double axis(int a, double t) const {
    double sum = 0;
    for (std::size_t i = 24 * static_cast<std::size_t>(a); i < 24 * static_cast<std::size_t>(a + 1); ++i) {
      sum += 0.04 * std::sin(2 * M_PI * hz[i] * t + phase[i]);
    }
    return sum;
  }
};

/// A manoeuvring airframe's angular rate: slow irregular swings plus turbulence, rad/s.
inline Eigen::Vector3d rate(double t) {
  static const Turbulence turbulence;
  return {0.6 * std::sin(1.3 * t) + 0.3 * std::sin(4.1 * t + 1) + 0.2 * std::sin(0.37 * t * t) + turbulence.axis(0, t),
          0.4 * std::sin(2.2 * t + 0.5) + 0.25 * std::cos(5.3 * t) + turbulence.axis(1, t),
          0.5 * std::sin(0.7 * t + 2) + 0.15 * std::sin(9.7 * t) + turbulence.axis(2, t)};
}

/// The rate sampled every `period_us` on a clock that reads `offset_us` + (1 + drift) t, in its
/// own mounting (a rotation: the magnitude is what is compared), with noise.
inline std::vector<ImuSample> gyro_log(double seconds, std::int64_t period_us, std::int64_t offset_us, double drift,
                                       const Eigen::Matrix3d& mounting, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 0.01);
  std::vector<ImuSample> out;
  for (std::int64_t t = 0; t < static_cast<std::int64_t>(seconds * 1e6); t += period_us) {
    const Eigen::Vector3d w = mounting * rate(static_cast<double>(t) * 1e-6);
    const auto clock = offset_us + static_cast<std::int64_t>(std::llround(static_cast<double>(t) * (1 + drift)));
    out.push_back({clock, w.x() + noise(rng), w.y() + noise(rng), w.z() + noise(rng), 0, 0, 0});
  }
  return out;
}

}  // namespace evalt::test
