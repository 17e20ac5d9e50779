#include "evalt/accumulation/edge_accumulator.hpp"

#include <algorithm>
#include <cstring>
#include <string>

#include "evalt/core/enum_names.hpp"
#include "evalt/core/error.hpp"

namespace evalt {
namespace {

constexpr EnumName<EdgeEncoding> encoding_names[] = {{EdgeEncoding::count, "count"},
                                                     {EdgeEncoding::polarity, "polarity"}};

/// cv::Mat::setTo is twice as slow as memset for the 300 KB clear that dominates small slices.
void fill(cv::Mat& image, int value) {
  if (image.isContinuous()) {
    std::memset(image.data, value, image.total());
  } else {
    image.setTo(cv::Scalar(value));
  }
}

[[noreturn]] void out_of_range(const Event& e, cv::Size size) {
  throw InputError("event stream", "event (" + std::to_string(e.x) + ", " + std::to_string(e.y) + ") at t " +
                                       std::to_string(e.t) + " us is outside the " + std::to_string(size.width) + "x" +
                                       std::to_string(size.height) + " edge image");
}

struct NoTimes {
  void add_inside(unsigned, unsigned, std::int64_t) noexcept {}
};
constexpr auto no_times = [] { return NoTimes{}; };

/// Each event's pixel becomes `value(pixel, event)`, and its time goes into `make_times()` (an
/// `EventTimeImage::Writer`, or none) in the same pass: the events are read once.
template <class MakeTimes, class Value>
void add_events(EventView events, cv::Mat& image, cv::Size size, MakeTimes make_times, Value value) {
  // Made here, not passed in: a byte store may alias anything the loop can reach, so a writer
  // in the caller's frame would have its state stored and read again for every event.
  auto times = make_times();
  const auto width = static_cast<unsigned>(size.width);
  const auto height = static_cast<unsigned>(size.height);
  const std::size_t stride = image.step[0];
  std::uint8_t* const base = image.data;
  for (const Event& e : events) {
    if (e.x >= width || e.y >= height) [[unlikely]]
      out_of_range(e, size);
    const unsigned x = e.x, y = e.y;  // read before the byte store, for the same reason
    const std::int64_t t = e.t;
    std::uint8_t* p = base + static_cast<std::size_t>(y) * stride + x;
    *p = static_cast<std::uint8_t>(value(*p, e));
    times.add_inside(x, y, t);
  }
}

/// The same with a time image that keeps one event in a stride: the edge image block by block,
/// then the kept events' times from the block just read (still in cache), with no branch per
/// event. `first_event`: the index of `events`' first in the slice.
template <class Value>
void add_events_and_some_times(EventView events, cv::Mat& image, cv::Size size, EventTimeImage& times,
                               std::uint64_t first_event, Value value) {
  constexpr std::size_t block = 2048;  // 32 KB of events
  const std::size_t stride = times.stride();
  std::size_t next = times.first_kept(first_event);
  for (std::size_t begin = 0; begin < events.size(); begin += block) {
    const EventView part = events.subspan(begin, std::min(block, events.size() - begin));
    add_events(part, image, size, no_times, value);  // checks every event
    EventTimeImage::Writer writer = times.writer();
    for (; next < begin + part.size(); next += stride) {
      const Event& e = events[next];
      writer.add_inside(e.x, e.y, e.t);
    }
  }
}

}  // namespace

EdgeEncoding parse_edge_encoding(std::string_view name) { return parse_enum(encoding_names, name, "edge encoding"); }

std::string_view to_string(EdgeEncoding encoding) noexcept { return enum_name(encoding_names, encoding); }

EdgeAccumulator::EdgeAccumulator(Config config) : config_(config) {
  const cv::Size r = config_.resolution;
  if (r.width < 1 || r.height < 1 || r.width > 65535 || r.height > 65535) {
    throw ConfigError("EdgeAccumulator: resolution must be 1..65535 on each side, got " + std::to_string(r.width) +
                      "x" + std::to_string(r.height));
  }
  if (config_.contribution < 1 || config_.contribution > 255) {
    throw ConfigError("EdgeAccumulator: contribution must be 1..255, got " + std::to_string(config_.contribution));
  }
  if (config_.neutral < 0 || config_.neutral > 255) {
    throw ConfigError("EdgeAccumulator: neutral must be 0..255, got " + std::to_string(config_.neutral));
  }
}

void EdgeAccumulator::accumulate(EventView events, cv::Mat& image) const {
  reset(image);
  add(events, image);
}

void EdgeAccumulator::reset(cv::Mat& image) const {
  image.create(config_.resolution, CV_8UC1);
  fill(image, config_.encoding == Encoding::count ? 0 : config_.neutral);
}

void EdgeAccumulator::check_started(const cv::Mat& image) const {
  const cv::Size size = config_.resolution;
  if (image.size() != size || image.type() != CV_8UC1) {
    throw ConfigError("EdgeAccumulator: add needs a " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                      " 8-bit image started by reset");
  }
}

void EdgeAccumulator::add_weighted(EventView events, cv::Mat& image, int w, EventTimeImage* times,
                                   std::uint64_t first_event) const {
  if (times != nullptr && times->size() != config_.resolution) {
    throw ConfigError("EdgeAccumulator: the event time image must be reset at the edge image's size");
  }
  const cv::Size size = config_.resolution;
  // Saturating add without a branch: the compiler emits a conditional move.
  const auto count = [w](int v, const Event&) { return v + w > 255 ? 255 : v + w; };
  const auto polarity = [w](int v, const Event& e) { return std::clamp(v + (e.polarity != 0 ? w : -w), 0, 255); };
  if (times != nullptr && times->stride() > 1) {
    config_.encoding == Encoding::count ? add_events_and_some_times(events, image, size, *times, first_event, count)
                                        : add_events_and_some_times(events, image, size, *times, first_event, polarity);
    return;
  }
  const auto writer = [times] { return times->writer(); };
  if (config_.encoding == Encoding::count) {
    times != nullptr ? add_events(events, image, size, writer, count)
                     : add_events(events, image, size, no_times, count);
  } else {
    times != nullptr ? add_events(events, image, size, writer, polarity)
                     : add_events(events, image, size, no_times, polarity);
  }
}

void EdgeAccumulator::add(EventView events, cv::Mat& image, EventTimeImage* times, std::uint64_t first_event) const {
  check_started(image);
  add_weighted(events, image, config_.contribution, times, first_event);
}

void EdgeAccumulator::add(EventView part, EventSampler& sampler, cv::Mat& image, EventTimeImage* times) const {
  check_started(image);
  const int w = config_.contribution;
  const bool scale = sampler.config().scale_contribution;
  const std::uint64_t first_event = sampler.seen();
  sampler.select(part, [&](EventView run, std::uint64_t stride) {
    const std::uint64_t scaled =
        (static_cast<std::uint64_t>(w) * stride + EventSampler::stride_unit / 2) / EventSampler::stride_unit;
    add_weighted(run, image, scale ? static_cast<int>(std::min<std::uint64_t>(scaled, 255)) : w, times,
                 first_event + static_cast<std::uint64_t>(run.data() - part.data()));
  });
}

}  // namespace evalt
