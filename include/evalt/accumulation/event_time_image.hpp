#pragma once
/// @file
/// A slice's event times beside its edge image: when each patch was seen.

#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core/types.hpp>

#include "evalt/core/event.hpp"

namespace evalt {

/// The sum of a slice's event times and their count in cells of 4x4 pixels, so that the mean
/// event time of any patch can be read.
///
/// An edge image shows each patch of ground where it was when its pixels fired, which is not
/// the slice's middle: where pixels fire rarely, a patch's events bunch wherever a texture's
/// edge crossed it (the time between a 21 px patch's mean events in two slices is a tenth off
/// the slices', one sigma, at 16 events a patch). The flow between two patches then spans the
/// difference of their mean times, not of the slices' mid-times; `rescale_to_mid_times`
/// (sparse_flow.hpp) corrects each vector by it.
///
/// Cells, not pixels: a patch's time needs no finer grain, and at 640x480 the cells (150 KB)
/// stay in cache while every event adds to one. A cell's count and its times' sum, whole
/// microseconds from an origin (the slice's first event), share 64 bits: exact up to 16
/// million events a cell and a sum of 10^12 us, so parts of a slice add up to the whole in any
/// order.
class EventTimeImage final {
public:
  static constexpr int cell_px = 4;

  /// Empties it for a slice on a sensor of `size` (each side 1..65535) whose times count from
  /// `origin_us`. The buffer is reallocated only when it grows.
  void reset(cv::Size size, std::int64_t origin_us);
  /// Adds `events` (inside the size: each is checked, out of range throws `InputError`).
  void add(EventView events);

  /// Adds events one at a time for a loop that checks their coordinates itself (the edge
  /// accumulator's, which fills both images in one pass over the events). Valid until the
  /// next `reset`.
  class Writer {
  public:
    /// `e` must lie inside the image's size.
    void add_inside(const Event& e) noexcept {
      const auto offset = static_cast<std::uint64_t>(e.t > origin_us_ ? e.t - origin_us_ : 0);  // before: at it
      cells_[static_cast<std::size_t>(e.y / unsigned{cell_px}) * columns_ + e.x / unsigned{cell_px}] +=
          (offset << count_bits) + 1;
    }

  private:
    friend class EventTimeImage;
    Writer(std::uint64_t* cells, std::size_t columns, std::int64_t origin_us) noexcept
        : cells_(cells), columns_(columns), origin_us_(origin_us) {}
    std::uint64_t* cells_;
    std::size_t columns_;
    std::int64_t origin_us_;
  };
  Writer writer() noexcept { return {cells_.data(), static_cast<std::size_t>(columns_), origin_us_}; }
  /// Adds the events of `other`, another part of the same slice: the same size and origin,
  /// else `ConfigError`.
  void add(const EventTimeImage& other);
  /// The mean time of the events in the cells that the square of `radius` pixels about `p`
  /// overlaps (clipped at the sensor's border), microseconds on the events' clock; empty when
  /// fewer than `min_events` fall in them, or `p` is not finite or lies outside the sensor.
  std::optional<double> mean_time_us(cv::Point2f p, int radius, int min_events) const;

  bool empty() const noexcept { return size_.width == 0; }
  cv::Size size() const noexcept { return size_; }
  std::int64_t origin_us() const noexcept { return origin_us_; }

private:
  // A cell packs its events' count (the low 24 bits) and their times' sum, whole microseconds
  // from the origin (the high 40): one 8-byte add per event.
  static constexpr int count_bits = 24;
  std::vector<std::uint64_t> cells_;  // row-major, columns_ per row
  cv::Size size_{0, 0};
  int columns_ = 0, rows_ = 0;
  std::int64_t origin_us_ = 0;
};

}  // namespace evalt
