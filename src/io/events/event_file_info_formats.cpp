// `describe_event_file` for the formats read in one pass: jAER AEDAT, Prophesee RAW and DAT,
// and the ROS bags. Each is decoded whole, since none holds a table of its counts.
#include "io/events/event_file_info_formats.hpp"

#include "evalt/io/bags/bag_reader.hpp"
#include "evalt/io/events/jaer_aedat.hpp"
#include "evalt/io/events/prophesee_dat.hpp"
#include "evalt/io/events/prophesee_raw.hpp"

namespace evalt::io_detail {

namespace {

void add_skipped(EventFileInfo& info, const char* what, std::int64_t count) {
  if (count > 0) info.skipped.push_back({what, count});
}

/// Counts the ON events of `source` and its time span, reading it to the end.
void count_events(EventSource& source, EventFileInfo& info) {
  EventBuffer batch;
  info.on_count = 0;
  while (source.read(batch)) {
    if (batch.empty()) continue;
    if (info.event_count == 0) info.first_t = batch.front().t;
    info.last_t = batch.back().t;
    info.event_count += static_cast<std::int64_t>(batch.size());
    for (const Event& e : batch) info.on_count += e.polarity;
  }
}

std::string_view bag_format_name(std::string_view container_format) {
  if (container_format == "ROS 1 bag") return "ros1-bag";
  if (container_format == "MCAP") return "mcap";
  return "ros2-sqlite";
}

}  // namespace

EventFileInfo describe_jaer_aedat(const std::filesystem::path& path, const EventFileInfoOptions& options) {
  const JaerAedatInfo jaer = JaerAedatReader::describe(path, {.salvage = options.salvage});
  EventFileInfo info;
  info.format = "aedat" + std::string(to_string(jaer.version));
  info.compression = "none";
  info.device = jaer.device;
  info.resolution = jaer.resolution;
  info.resolution_declared = true;
  info.event_count = jaer.counts.events;
  info.on_count = jaer.counts.on_events;
  info.first_t = jaer.first_t;
  info.last_t = jaer.last_t;
  info.imu_samples = jaer.counts.imu_samples;
  info.packets = jaer.counts.packets;
  add_skipped(info, "APS samples", jaer.counts.aps_samples);
  add_skipped(info, "frames", jaer.counts.frames);
  add_skipped(info, "invalid events", jaer.counts.invalid);
  add_skipped(info, "IMU words outside a whole sample", jaer.counts.imu_incomplete);
  add_skipped(info, "special events", jaer.counts.special);
  add_skipped(info, "events of other types or sources", jaer.counts.other);
  info.salvaged = jaer.salvaged;
  return info;
}

EventFileInfo describe_prophesee(const std::filesystem::path& path, bool dat, const EventFileInfoOptions& options) {
  EventFileInfo info;
  info.compression = "none";
  info.resolution_declared = true;
  EvtDecoderCounts counts;
  if (dat) {
    PropheseeDatReader reader(path, {.salvage = options.salvage});
    info.format = "dat";
    info.resolution = reader.resolution();
    count_events(reader, info);
    counts = reader.counts();
    info.salvaged = reader.salvage_summary();
  } else {
    PropheseeRawReader reader(path, {.salvage = options.salvage});
    switch (reader.encoding()) {
      case PropheseeEncoding::evt2: info.format = "evt2.0"; break;
      case PropheseeEncoding::evt21: info.format = "evt2.1"; break;
      case PropheseeEncoding::evt3: info.format = "evt3.0"; break;
    }
    info.resolution = reader.resolution();
    for (const auto& [key, value] : reader.header()) {
      if (key == "camera_integrator_name" || key == "integrator_name") info.device = value;
    }
    count_events(reader, info);
    counts = reader.counts();
    info.salvaged = reader.salvage_summary();
  }
  add_skipped(info, "external triggers", counts.triggers);
  add_skipped(info, "words of no use here", counts.skipped_words);
  return info;
}

EventFileInfo describe_bag(const std::filesystem::path& path, const EventFileInfoOptions& options) {
  BagReader reader(path, {.events_topic = options.events_topic,
                          .imu_topic = options.imu_topic,
                          .pose_topic = options.pose_topic,
                          .salvage = options.salvage});
  const BagSummary bag = reader.summarize();
  EventFileInfo info;
  info.format = bag_format_name(bag.format);
  info.compression = bag.compression;
  info.data_table = bag.indexed;
  info.time_source = bag.time_source;
  info.salvaged = reader.container().salvage_summary();
  info.resolution = bag.resolution;
  info.resolution_declared = bag.resolution.width > 0;
  info.event_count = bag.events;
  info.on_count = -1;
  info.first_t = bag.first_t;
  info.last_t = bag.last_t;
  info.imu_samples = bag.imu_samples;
  info.pose_samples = bag.poses;
  info.range_samples = bag.ranges;
  for (const BagTopic& t : bag.topics) {
    EventFileTopic topic{t.name, t.type, t.messages, ""};
    if (t.name == bag.events_topic) topic.role = "events";
    if (t.name == bag.imu_topic) topic.role = "imu";
    if (t.name == bag.pose_topic) topic.role = "pose";
    if (t.name == bag.range_topic) topic.role = "range";
    info.topics.push_back(std::move(topic));
  }
  return info;
}

}  // namespace evalt::io_detail
