#include "evalt/accumulation/event_time_image.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include <opencv2/core.hpp>

#include "evalt/core/error.hpp"

namespace evalt {

void EventTimeImage::reset(cv::Size size, std::int64_t origin_us) {
  if (size.width < 1 || size.height < 1 || size.width > 65535 || size.height > 65535) {
    throw ConfigError("EventTimeImage: size must be 1..65535 on each side, got " + std::to_string(size.width) + "x" +
                      std::to_string(size.height));
  }
  sums_.create(size, CV_32FC2);
  std::memset(sums_.data, 0, sums_.total() * sums_.elemSize());  // created continuous
  origin_us_ = origin_us;
}

void EventTimeImage::add(EventView events) {
  const auto width = static_cast<unsigned>(sums_.cols), height = static_cast<unsigned>(sums_.rows);
  auto* const base = reinterpret_cast<float*>(sums_.data);
  for (const Event& e : events) {
    if (e.x >= width || e.y >= height) [[unlikely]] {
      throw InputError("event stream", "event (" + std::to_string(e.x) + ", " + std::to_string(e.y) + ") at t " +
                                           std::to_string(e.t) + " us is outside the " + std::to_string(width) + "x" +
                                           std::to_string(height) + " event time image");
    }
    float* p = base + 2 * (static_cast<std::size_t>(e.y) * width + e.x);
    p[0] += static_cast<float>(e.t - origin_us_);
    p[1] += 1.0f;
  }
}

void EventTimeImage::add(const EventTimeImage& other) {
  if (other.size() != size() || other.origin_us_ != origin_us_) {
    throw ConfigError("EventTimeImage: only a part of the same slice can be added (the same size and origin)");
  }
  cv::add(sums_, other.sums_, sums_);
}

std::optional<double> EventTimeImage::mean_time_us(cv::Point2f p, int radius, int min_events) const {
  if (!(std::isfinite(p.x) && std::isfinite(p.y)) || empty()) return std::nullopt;
  const long cx = std::lround(p.x), cy = std::lround(p.y);
  if (cx < 0 || cy < 0 || cx >= sums_.cols || cy >= sums_.rows) return std::nullopt;
  const int r = std::max(radius, 0);
  const int x0 = static_cast<int>(std::max(0L, cx - r)), x1 = static_cast<int>(std::min<long>(sums_.cols - 1, cx + r));
  const int y0 = static_cast<int>(std::max(0L, cy - r)), y1 = static_cast<int>(std::min<long>(sums_.rows - 1, cy + r));
  double sum = 0, count = 0;
  for (int y = y0; y <= y1; ++y) {
    const float* row = sums_.ptr<float>(y);
    for (int x = x0; x <= x1; ++x) {
      sum += row[2 * x];
      count += row[2 * x + 1];
    }
  }
  if (count < std::max(min_events, 1)) return std::nullopt;
  return static_cast<double>(origin_us_) + sum / count;
}

}  // namespace evalt
