#include "packet_decoding.hpp"

#include <utility>

namespace evalt::aedat4 {

std::string append_events(const EventVector& elements, EventCursor& cursor, EventBuffer& batch) {
  const std::size_t before = batch.size();
  bool in_order = true;
  std::string problem = convert_events(elements, cursor.resolution, batch, in_order);
  EventCursor after = cursor;  // taken over only with the whole packet
  // An event that goes back too far comes before the one convert_events stopped at.
  if (std::string order = order_events(after, batch, before, in_order); !order.empty()) problem = std::move(order);
  if (!problem.empty()) {
    batch.resize(before);
    return problem;
  }
  cursor = after;
  return {};
}

std::string convert_events(const EventVector& elements, cv::Size resolution, EventBuffer& batch, bool& in_order) {
  const int w = resolution.width, h = resolution.height;
  batch.reserve(batch.size() + elements.size());
  std::int64_t previous = INT64_MIN;
  bool ordered = true;
  for (const fb::Event* e : elements) {
    const int x = e->x(), y = e->y();
    if (x < 0 || y < 0 || (w > 0 && (x >= w || y >= h))) {
      in_order = ordered;
      return "event (" + std::to_string(x) + ", " + std::to_string(y) + ") outside the " + std::to_string(w) + "x" +
             std::to_string(h) + " sensor";
    }
    const std::int64_t t = e->t();
    if (t > max_event_time_us || t < -max_event_time_us) {
      in_order = ordered;
      return "event timestamp " + std::to_string(t) + " us is beyond +-2^62 us";
    }
    ordered = ordered && t >= previous;
    previous = t;
    batch.push_back(
        {t, static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y), static_cast<std::uint8_t>(e->on() ? 1 : 0)});
  }
  in_order = ordered;
  return {};
}

std::string order_events(EventCursor& cursor, EventBuffer& batch, std::size_t from, bool in_order) {
  if (from == batch.size()) return {};
  const std::int64_t first = batch[from].t;
  if (in_order && first >= cursor.skip_before_t && first >= cursor.latest_t) {
    cursor.latest_t = batch.back().t;
    return {};
  }
  std::int64_t latest = cursor.latest_t;
  std::size_t kept = from;
  for (std::size_t i = from; i < batch.size(); ++i) {
    std::int64_t t = batch[i].t;
    if (t < cursor.skip_before_t) continue;
    if (t < latest) {
      if (time_behind(latest, t) > static_cast<std::uint64_t>(cursor.reorder_tolerance_us)) {
        return "event timestamp " + std::to_string(t) + " us goes back " + std::to_string(time_behind(latest, t)) +
               " us";
      }
      t = latest;
    }
    latest = t;
    batch[kept] = batch[i];
    batch[kept++].t = t;
  }
  batch.resize(kept);
  cursor.latest_t = latest;
  return {};
}

}  // namespace evalt::aedat4
