#include "packet_decoding.hpp"

namespace evalt::aedat4 {

std::string append_events(const EventVector& elements, EventCursor& cursor, EventBuffer& batch) {
  const std::size_t before = batch.size();
  const int w = cursor.resolution.width, h = cursor.resolution.height;
  batch.reserve(before + elements.size());
  std::int64_t latest = cursor.latest_t;  // taken over only with the whole packet
  for (const fb::Event* e : elements) {
    const int x = e->x(), y = e->y();
    if (x < 0 || y < 0 || (w > 0 && (x >= w || y >= h))) {
      batch.resize(before);
      return "event (" + std::to_string(x) + ", " + std::to_string(y) + ") outside the " + std::to_string(w) + "x" +
             std::to_string(h) + " sensor";
    }
    std::int64_t t = e->t();
    if (t > max_event_time_us || t < -max_event_time_us) {
      batch.resize(before);
      return "event timestamp " + std::to_string(t) + " us is beyond +-2^62 us";
    }
    if (t < cursor.skip_before_t) continue;
    if (t < latest) {
      if (time_behind(latest, t) > static_cast<std::uint64_t>(cursor.reorder_tolerance_us)) {
        batch.resize(before);
        return "event timestamp " + std::to_string(t) + " us goes back " + std::to_string(time_behind(latest, t)) +
               " us";
      }
      t = latest;
    }
    latest = t;
    batch.push_back(
        {t, static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y), static_cast<std::uint8_t>(e->on() ? 1 : 0)});
  }
  cursor.latest_t = latest;
  return {};
}

}  // namespace evalt::aedat4
