#include "evalt/accumulation/event_time_image.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "evalt/core/error.hpp"

namespace evalt {

void EventTimeImage::reset(cv::Size size, std::int64_t origin_us, std::uint64_t stride) {
  if (size.width < 1 || size.height < 1 || size.width > 65535 || size.height > 65535) {
    throw ConfigError("EventTimeImage: size must be 1..65535 on each side, got " + std::to_string(size.width) + "x" +
                      std::to_string(size.height));
  }
  if (stride < 1 || stride > max_stride) {
    throw ConfigError("EventTimeImage: the stride must be 1.." + std::to_string(max_stride) + ", got " +
                      std::to_string(stride));
  }
  size_ = size;
  columns_ = (size.width + cell_px - 1) / cell_px;
  const int rows = (size.height + cell_px - 1) / cell_px;
  cells_.assign(static_cast<std::size_t>(columns_) * static_cast<std::size_t>(rows), 0);
  origin_us_ = origin_us;
  stride_ = stride;
  late_ = 0;
}

void EventTimeImage::add(EventView events, std::uint64_t first_event) {
  const auto width = static_cast<unsigned>(size_.width), height = static_cast<unsigned>(size_.height);
  Writer w = writer();
  std::uint64_t skip = first_kept(first_event);
  for (const Event& e : events) {
    if (e.x >= width || e.y >= height) [[unlikely]] {
      throw InputError("event stream", "event (" + std::to_string(e.x) + ", " + std::to_string(e.y) + ") at t " +
                                           std::to_string(e.t) + " us is outside the " + std::to_string(width) + "x" +
                                           std::to_string(height) + " event time image");
    }
    if (skip == 0) {
      w.add_inside(e);
      skip = stride_;
    }
    --skip;
  }
}

void EventTimeImage::add(const EventTimeImage& other) {
  if (other.size_ != size_ || other.origin_us_ != origin_us_ || other.stride_ != stride_) {
    throw ConfigError("EventTimeImage: only a part of the same slice can be added (the same size, origin and stride)");
  }
  for (std::size_t i = 0; i < cells_.size(); ++i) cells_[i] += other.cells_[i];
  late_ |= other.late_;
}

std::optional<double> EventTimeImage::mean_time_us(cv::Point2f p, int radius, int min_events) const {
  if (!(std::isfinite(p.x) && std::isfinite(p.y)) || empty() || late_ > max_offset_us) return std::nullopt;
  const long x = std::lround(p.x), y = std::lround(p.y);
  if (x < 0 || y < 0 || x >= size_.width || y >= size_.height) return std::nullopt;
  const long r = std::max(radius, 0);
  const auto cell_of = [](long v, long limit) { return static_cast<int>(std::clamp(v, 0L, limit - 1) / cell_px); };
  const int x0 = cell_of(x - r, size_.width), x1 = cell_of(x + r, size_.width);
  const int y0 = cell_of(y - r, size_.height), y1 = cell_of(y + r, size_.height);
  std::uint64_t sum = 0, count = 0;
  constexpr std::uint64_t count_mask = (std::uint64_t{1} << count_bits) - 1;
  for (int cy = y0; cy <= y1; ++cy) {
    const std::uint64_t* row = cells_.data() + static_cast<std::size_t>(cy) * static_cast<std::size_t>(columns_);
    for (int cx = x0; cx <= x1; ++cx) {
      sum += row[cx] >> count_bits;
      count += row[cx] & count_mask;
    }
  }
  if (count < static_cast<std::uint64_t>(std::max(min_events, 1))) return std::nullopt;
  return static_cast<double>(origin_us_) + static_cast<double>(sum) / static_cast<double>(count);
}

}  // namespace evalt
