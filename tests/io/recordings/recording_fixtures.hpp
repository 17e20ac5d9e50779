#pragma once
// One small recording of each format evalt reads, built by the test writers from known events,
// and the events a reader must give back (after the format's documented mapping: the jAER
// writers encode evalt's pixel with jAER's flipped axes, so the events come back as given).
#include <filesystem>
#include <string>
#include <vector>

#include "evalt/core/event.hpp"
#include "io/bags/bag_test_writer.hpp"
#include "io/bags/mcap_test_writer.hpp"
#include "io/events/jaer_aedat_writer.hpp"
#include "io/events/prophesee_test_writer.hpp"

namespace evalt::test {

struct RecordingFixture {
  std::string name;    ///< the file's name in the folder
  std::string format;  ///< as `evalt info` names it
  std::string bytes;
  EventBuffer events;  ///< what must read back
};

/// dvs_msgs/EventArray messages of up to `per_message` events, ROS 1 or CDR.
inline std::vector<Bytes> event_arrays(const EventBuffer& events, int width, int height, bool cdr,
                                       std::size_t per_message = 150) {
  std::vector<Bytes> out;
  for (std::size_t at = 0; at < events.size(); at += per_message) {
    PayloadWriter w = cdr ? PayloadWriter::cdr_le() : PayloadWriter::ros1();
    const std::size_t end = std::min(at + per_message, events.size());
    const auto t0 = static_cast<std::uint64_t>(events[at].t);
    w.header(static_cast<std::uint32_t>(t0 / 1'000'000), static_cast<std::uint32_t>(t0 % 1'000'000 * 1000), "cam");
    w.u32(static_cast<std::uint32_t>(height)).u32(static_cast<std::uint32_t>(width));
    w.u32(static_cast<std::uint32_t>(end - at));
    for (std::size_t i = at; i < end; ++i) {
      const Event& e = events[i];
      const auto t = static_cast<std::uint64_t>(e.t);
      // Nanoseconds that floor back to the microsecond.
      w.u16(e.x).u16(e.y).time(static_cast<std::uint32_t>(t / 1'000'000),
                               static_cast<std::uint32_t>(t % 1'000'000 * 1000 + i % 1000));
      w.u8(e.polarity);
    }
    out.push_back(w.bytes);
  }
  return out;
}

inline std::string as_string(const Bytes& b) { return std::string(b.begin(), b.end()); }

/// The events as `evalt convert` writes CSV: `t,x,y,p`, one event a line.
inline std::string events_csv(const EventBuffer& events) {
  std::string csv = "t,x,y,p\n";
  for (const Event& e : events)
    csv += std::to_string(e.t) + "," + std::to_string(e.x) + "," + std::to_string(e.y) + "," +
           std::to_string(e.polarity) + "\n";
  return csv;
}

inline std::vector<RecordingFixture> recording_fixtures() {
  namespace pr = prophesee;
  std::vector<RecordingFixture> out;
  const EventBuffer e240 = pr::random_events(1500, 240, 180, 1'000'000, 5, 1);
  const EventBuffer e346 = pr::random_events(1500, 346, 260, 2'000'000, 5, 2);
  const EventBuffer e640 = pr::random_events(2500, 640, 480, 3'000'000, 3, 3);
  out.push_back({"davis240.aedat", "aedat2.0", aedat2_file("eu.seebetter.ini.chips.davis.DAVIS240C", {240, 180}, e240),
                 e240});
  out.push_back({"davis346.aedat", "aedat2.0", aedat2_file("eu.seebetter.ini.chips.davis.Davis346B", {346, 260}, e346),
                 e346});
  out.push_back({"davis346_31.aedat", "aedat3.1", aedat31_file("DAVIS346B", e346, {}, 400), e346});
  out.push_back({"evt2.raw", "evt2.0", pr::raw_header("2.0", "", 640, 480) + pr::encode_evt2(e640, 9), e640});
  out.push_back({"evt21.raw", "evt2.1", pr::raw_header("2.1", "", 640, 480) + pr::encode_evt21(e640, false, 9), e640});
  out.push_back({"evt3.raw", "evt3.0", pr::raw_header("3.0", "", 640, 480) + pr::encode_evt3(e640, 9), e640});
  out.push_back({"cd.dat", "dat", pr::encode_dat(e640, 640, 480), e640});
  {
    Ros1BagWriter w;
    w.compression = "bz2";
    w.connections = {{0, "/dvs/events", "dvs_msgs/EventArray", "5e8beee5a6c107e504c2e78903c224b8", ""}};
    std::size_t k = 0;
    for (const Bytes& m : event_arrays(e346, 346, 260, false)) {
      if (k++ % 3 == 0) w.chunks.emplace_back();
      w.chunks.back().push_back({0, static_cast<std::uint64_t>(e346.back().t) * 1000 + k, m});
    }
    out.push_back({"dvs.bag", "ros1-bag", as_string(w.bytes()), e346});
  }
  {
    test_mcap::FileBuilder f;
    const Bytes schema = test_mcap::schema(1, "dvs_msgs/msg/EventArray", "# EventArray");
    const Bytes channel = test_mcap::channel(1, 1, "/dvs/events");
    f.append(schema);
    f.append(channel);
    f.summary.insert(f.summary.end(), schema.begin(), schema.end());
    f.summary.insert(f.summary.end(), channel.begin(), channel.end());
    std::uint32_t k = 0;
    for (const Bytes& m : event_arrays(e240, 240, 180, true)) {
      f.append(test_mcap::message(1, k, static_cast<std::uint64_t>(e240.back().t) * 1000 + k, m));
      ++f.counts[1], ++f.messages, ++k;
    }
    out.push_back({"dvs.mcap", "mcap", as_string(f.finish(true)), e240});
  }
  {
    out.push_back({"events.csv", "csv", events_csv(e346), e346});
  }
  return out;
}

}  // namespace evalt::test
