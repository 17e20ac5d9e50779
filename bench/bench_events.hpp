#pragma once
// Realistic event streams for the benchmarks, built outside the timing loops.

#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>

#include "evalt/core/event.hpp"

namespace evalt::bench {

enum class Layout { uniform, clustered };

/// `n` events over a `width` x `height` sensor at `meps` million events per second.
/// `clustered` puts them on a few hundred short line segments, as edges moving over the
/// sensor produce (many events per pixel, good cache locality); `uniform` scatters them.
inline EventBuffer make_events(std::size_t n, Layout layout, int width = 640, int height = 480, double meps = 20.0,
                               std::uint32_t seed = 1) {
  std::mt19937 rng(seed);
  EventBuffer events(n);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  struct Segment {
    double x0, y0, dx, dy;
  };
  std::vector<Segment> segments(300);
  for (auto& s : segments) {
    const double a = u(rng) * 6.283185307;
    s = {u(rng) * width, u(rng) * height, std::cos(a) * 30, std::sin(a) * 30};
  }
  for (std::size_t i = 0; i < n; ++i) {
    int x, y;
    if (layout == Layout::uniform) {
      x = static_cast<int>(rng() % static_cast<unsigned>(width));
      y = static_cast<int>(rng() % static_cast<unsigned>(height));
    } else {
      const auto& s = segments[rng() % segments.size()];
      const double k = u(rng);
      x = std::clamp(static_cast<int>(s.x0 + k * s.dx + (u(rng) - 0.5) * 2), 0, width - 1);
      y = std::clamp(static_cast<int>(s.y0 + k * s.dy + (u(rng) - 0.5) * 2), 0, height - 1);
    }
    events[i] = {.t = static_cast<std::int64_t>(static_cast<double>(i) / meps),
                 .x = static_cast<std::uint16_t>(x),
                 .y = static_cast<std::uint16_t>(y),
                 .polarity = static_cast<std::uint8_t>(rng() & 1)};
  }
  // Guard against a degenerate input that would time an empty loop.
  if (n > 1 && events.front().t == events.back().t) throw std::logic_error("benchmark stream has one timestamp");
  return events;
}

}  // namespace evalt::bench
