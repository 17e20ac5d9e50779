#pragma once
/// @file
/// Wall-clock timing of a stage, as the per-slice timing fields report it.

#include <chrono>

namespace evalt {

/// Milliseconds of steady-clock time since construction or the last `restart`.
class Stopwatch {
public:
  Stopwatch() noexcept : start_(std::chrono::steady_clock::now()) {}
  double ms() const noexcept {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
  }
  /// The time so far; starts again from now.
  double restart() noexcept {
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double, std::milli>(now - start_).count();
    start_ = now;
    return elapsed;
  }

private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace evalt
