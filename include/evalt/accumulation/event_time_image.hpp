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
/// microseconds from an origin (the slice's first event), share 64 bits: exact for slices of
/// up to 2^20 us (1.05 s) and 2^20 events a cell, so parts of a slice add up to the whole in
/// any order. A slice with an event later than that has no times (`mean_time_us` is empty);
/// a cell of more events (4096 a pixel, which no sensor fires) reads a wrong time.
///
/// On a busy sensor it may keep one event in `stride`: those whose index among the slice's
/// events is a multiple of it. A patch of a dense slice has thousands of events, and their
/// times' add costs as much as the edge image's. By index, not by time or place, the subset
/// depends on no split of the slice into parts, and a loop takes it without a branch per event.
class EventTimeImage final {
public:
  static constexpr int cell_px = 4;
  static constexpr std::uint64_t max_stride = std::uint64_t{1} << 20;

  /// Empties it for a slice on a sensor of `size` (each side 1..65535) whose times count from
  /// `origin_us`, keeping the events whose index in the slice is a multiple of `stride`
  /// (1..max_stride). The buffer is reallocated only when it grows.
  void reset(cv::Size size, std::int64_t origin_us, std::uint64_t stride = 1);
  /// Adds the kept ones of `events`, the slice's from index `first_event` on (each inside the
  /// size: all are checked, one out of range throws `InputError`).
  void add(EventView events, std::uint64_t first_event = 0);
  std::uint64_t stride() const noexcept { return stride_; }
  /// Where the first event to keep lies in a part whose first event has index `first_event`.
  std::uint64_t first_kept(std::uint64_t first_event) const noexcept {
    return (stride_ - first_event % stride_) % stride_;
  }

  /// Adds events one at a time for a loop that checks their coordinates itself (the edge
  /// accumulator's, which fills both images in one pass over the events). It tells the image
  /// how late its events came when it goes; one at a time, until the next `reset`.
  class Writer {
  public:
    /// `e` must lie inside the image's size. An event before the origin counts as at it.
    void add_inside(const Event& e) noexcept { add_inside(e.x, e.y, e.t); }
    /// The same for an event already read, so that a loop that stores through a byte pointer
    /// (which may alias anything) need not read it again.
    void add_inside(unsigned x, unsigned y, std::int64_t t) noexcept {
      // Unsigned: a hostile time far from the origin must not overflow. An offset past
      // max_offset_us spills only into the sum's high bits, never the count's, and `late_`
      // then hides the slice's times.
      const std::uint64_t offset =
          t > origin_us_ ? static_cast<std::uint64_t>(t) - static_cast<std::uint64_t>(origin_us_) : 0;
      late_ |= offset;
      cells_[(y / unsigned{cell_px}) * columns_ + x / unsigned{cell_px}] += (offset << count_bits) + 1;
    }
    ~Writer() { image_.late_ |= late_; }
    Writer(const Writer&) = delete;
    Writer& operator=(const Writer&) = delete;

  private:
    friend class EventTimeImage;
    explicit Writer(EventTimeImage& image) noexcept
        : image_(image),
          cells_(image.cells_.data()),
          columns_(static_cast<std::size_t>(image.columns_)),
          origin_us_(image.origin_us_) {}
    EventTimeImage& image_;
    std::uint64_t* cells_;
    std::size_t columns_;
    std::int64_t origin_us_;
    std::uint64_t late_ = 0;  // every offset or'd: past max_offset_us, the slice was too long
  };
  Writer writer() noexcept { return Writer(*this); }
  /// Adds the events of `other`, another part of the same slice: the same size, origin and
  /// stride, else `ConfigError`.
  void add(const EventTimeImage& other);
  /// The mean time of the events in the cells that the square of `radius` pixels about `p`
  /// overlaps (clipped at the sensor's border), microseconds on the events' clock; empty when
  /// fewer than `min_events` kept ones fall in them (a mean of few is no surer for the events
  /// they stand for), or `p` is not finite or lies outside the sensor.
  std::optional<double> mean_time_us(cv::Point2f p, int radius, int min_events) const;

  bool empty() const noexcept { return size_.width == 0; }
  cv::Size size() const noexcept { return size_; }
  std::int64_t origin_us() const noexcept { return origin_us_; }

private:
  // A cell packs its events' count (the low 20 bits) and their times' sum, whole microseconds
  // from the origin (the high 44): one 8-byte add per event. 2^20 events of under 2^20 us each
  // sum below 2^40.
  static constexpr int count_bits = 20;
  static constexpr std::uint64_t max_offset_us = (std::uint64_t{1} << 20) - 1;
  std::uint64_t late_ = 0;            // the writers' offsets, or'd
  std::vector<std::uint64_t> cells_;  // row-major, columns_ per row
  cv::Size size_{0, 0};
  int columns_ = 0;
  std::int64_t origin_us_ = 0;
  std::uint64_t stride_ = 1;
};

}  // namespace evalt
