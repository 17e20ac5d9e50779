#pragma once
/// @file
/// Events to an edge image (thesis section 4.2.2, equation 4.1).

#include <cstdint>
#include <string_view>

#include <opencv2/core/mat.hpp>

#include "evalt/accumulation/event_sampler.hpp"
#include "evalt/accumulation/event_time_image.hpp"
#include "evalt/core/event.hpp"

namespace evalt {

/// How events become pixel values; see EdgeAccumulator.
enum class EdgeEncoding { count, polarity };

/// Parses "count" or "polarity"; throws `ConfigError` otherwise.
EdgeEncoding parse_edge_encoding(std::string_view name);
std::string_view to_string(EdgeEncoding encoding) noexcept;

/// EdgeAccumulator's parameters (thesis section 4.2.2).
struct EdgeAccumulatorConfig {
  cv::Size resolution{640, 480};  ///< image size (width, height), pixels, each 1..65535
  int contribution = 100;         ///< w, the event contribution, 1..255 (thesis: 70 or 100)
  EdgeEncoding encoding = EdgeEncoding::count;
  int neutral = 128;  ///< polarity encoding only: the bias b, 0..255
};

/// Accumulates a slice's events into an 8-bit edge image.
///
/// `Encoding::count` (the thesis' choice, eq. 4.1): I(x,y) = min(255, w * events at (x,y)),
/// polarity ignored, background 0. The zero background is what lets the feature detector use
/// the image as its own mask and skip the (mostly empty) background.
///
/// `Encoding::polarity` (kept for comparison): I(x,y) = clamp(128 + w * (ON - OFF) in event
/// order, 0, 255): every pixel without events is 128.
///
/// Relation to the FAST threshold of the next stage: with `count`, a pixel hit by k events
/// is min(255, k w); with w = 100 a single-event edge is 100 against a background of 0, so a
/// FAST threshold below w fires on single-event edges and one between w and 2w needs two
/// events. With `polarity` the contrast of one event is only w against 128.
///
/// Events must lie inside `resolution`: coordinates are validated once, where events enter
/// the library (the readers); here an out-of-range event throws `InputError` rather than
/// writing outside the image, at the cost of one well-predicted compare per event.
class EdgeAccumulator final {
public:
  using Encoding = EdgeEncoding;
  using Config = EdgeAccumulatorConfig;

  /// Validates the config; throws `ConfigError` with the bad value.
  explicit EdgeAccumulator(Config config = {});

  /// Writes the edge image of `events` into `image` (CV_8UC1, `resolution`). `image` is
  /// (re)allocated only when it does not already have that size and type, so passing the
  /// same Mat slice after slice reuses its buffer.
  void accumulate(EventView events, cv::Mat& image) const;

  /// The same in pieces, for a slice whose events arrive in several batches (no gathering
  /// copy): `reset` starts the image (allocating as `accumulate` does) and each `add` adds a
  /// piece; the image after the last piece equals `accumulate` of all of them.
  void reset(cv::Mat& image) const;
  /// Adds `events` to an image started by `reset`; throws `ConfigError` if `image` does not
  /// have this accumulator's size and type. With `times` (reset at the same size), their times
  /// go there too, in the same pass over the events; `first_event` is the index of `events`'
  /// first in its slice, which says which of them a time image of a stride over 1 keeps.
  void add(EventView events, cv::Mat& image, EventTimeImage* times = nullptr, std::uint64_t first_event = 0) const;
  /// Adds the events of `part` (the slice's next events) that `sampler` takes, to an image
  /// started by `reset`. With the sampler's `scale_contribution` each adds w times the stride
  /// it was taken at, at most 255; else w. With `times`, the taken events' times go there too
  /// (with a stride over 1, those of them that it keeps by their index in the slice, the
  /// sampler's count of the events handed to it before `part`).
  void add(EventView part, EventSampler& sampler, cv::Mat& image, EventTimeImage* times = nullptr) const;

  const Config& config() const noexcept { return config_; }

private:
  void check_started(const cv::Mat& image) const;
  void add_weighted(EventView events, cv::Mat& image, int w, EventTimeImage* times, std::uint64_t first_event) const;

  Config config_;
};

}  // namespace evalt
