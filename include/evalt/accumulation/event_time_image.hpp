#pragma once
/// @file
/// A slice's event times per pixel, beside its edge image: when each patch was seen.

#include <cstdint>
#include <optional>

#include <opencv2/core/mat.hpp>

#include "evalt/core/event.hpp"

namespace evalt {

/// Per pixel, the sum of a slice's event times and their count, so that the mean event time
/// of any patch can be read.
///
/// An edge image shows each patch of ground where it was when its pixels fired, which is not
/// the slice's middle: where pixels fire rarely, a patch's events bunch wherever a texture's
/// edge crossed it (a tenth of the window, one sigma, at 16 events in a 21 px patch). The
/// flow between two patches then spans the difference of their mean times, not of the
/// slices' mid-times; `rescale_to_mid_times` (sparse_flow.hpp) corrects each vector by it.
///
/// Times are kept in microseconds from an origin (the slice's first event) as floats: exact to
/// about a microsecond for windows up to a second and a pixel's few hundred events.
class EventTimeImage final {
public:
  /// Empties it for a slice at `size` (each side 1..65535) whose times count from
  /// `origin_us`. The buffer is reallocated only when the size changes.
  void reset(cv::Size size, std::int64_t origin_us);
  /// Adds `events` (inside the size: each is checked, out of range throws `InputError`).
  void add(EventView events);
  /// Adds the events of `other`, another part of the same slice: the same size and origin,
  /// else `ConfigError`.
  void add(const EventTimeImage& other);
  /// The mean time of the events in the square of `radius` pixels about `p` (clipped at the
  /// image's border), microseconds on the events' clock; empty when fewer than `min_events`
  /// fall in it, or `p` is not finite or lies outside the image.
  std::optional<double> mean_time_us(cv::Point2f p, int radius, int min_events) const;

  bool empty() const noexcept { return sums_.empty(); }
  cv::Size size() const noexcept { return sums_.size(); }
  std::int64_t origin_us() const noexcept { return origin_us_; }

private:
  cv::Mat sums_;  // CV_32FC2: the times' sum from the origin, microseconds; the count
  std::int64_t origin_us_ = 0;
};

}  // namespace evalt
