#include "evalt/io/events/event_file_info.hpp"

#include <algorithm>
#include <cstdio>
#include <string_view>

#include <nlohmann/json.hpp>

#include "evalt/core/error.hpp"
#include "evalt/io/events/aedat4.hpp"
#include "evalt/io/events/csv_event_reader.hpp"
#include "evalt/io/events/event_file.hpp"
#include "evalt/io/events/event_file_format.hpp"
#include "io/events/event_file_info_formats.hpp"

namespace evalt {

namespace {

EventFileInfo describe_aedat4(const std::filesystem::path& path, EventFileInfoOptions options) {
  Aedat4Reader reader(path, {.salvage = options.salvage, .io_threads = options.io_threads});
  const bool decode = options.decode || options.salvage;
  EventFileInfo info;
  info.format = "aedat4";
  info.compression = std::string(to_string(reader.compression()));
  info.data_table = reader.has_data_table();
  info.packets = static_cast<std::int64_t>(reader.packets().size());
  for (const Aedat4Stream& s : reader.streams()) {
    EventFileStream out{s.id, s.name, s.type, s.resolution, 0, reader.has_data_table() ? 0 : -1};
    for (const Aedat4Packet& p : reader.packets()) {
      if (p.stream_id != s.id) continue;
      ++out.packets;
      if (out.elements >= 0) out.elements += p.elements;
    }
    info.streams.push_back(out);
  }
  const Aedat4Stream* events = reader.event_stream();
  if (events != nullptr) {
    info.resolution = events->resolution;
    info.resolution_declared = events->resolution.width > 0;
  }
  bool first = true;
  if (events != nullptr && reader.has_data_table() && !decode) {
    info.on_count = -1;
    for (const Aedat4Packet& p : reader.packets()) {
      if (p.stream_id != events->id || p.elements <= 0) continue;
      info.event_count += p.elements;
      if (first) info.first_t = p.t_start;
      info.first_t = std::min(info.first_t, p.t_start);
      info.last_t = first ? p.t_end : std::max(info.last_t, p.t_end);
      first = false;
    }
  } else if (events != nullptr) {
    EventBuffer batch;
    while (reader.read_events(batch)) {
      if (first) info.first_t = batch.front().t;
      first = false;
      info.last_t = batch.back().t;
      info.event_count += static_cast<std::int64_t>(batch.size());
      for (const Event& e : batch) info.on_count += e.polarity;
    }
    for (auto& s : info.streams) {
      if (s.id == events->id) s.elements = info.event_count;
    }
  }
  if (const Aedat4Stream* imu = reader.imu_stream()) {
    for (const auto& s : info.streams) {
      if (s.id == imu->id) info.imu_samples = s.elements;
    }
    if (info.imu_samples < 0 || decode) info.imu_samples = static_cast<std::int64_t>(reader.read_imu().size());
  }
  info.salvaged = reader.salvage_summary();
  return info;
}

}  // namespace

EventFileInfo describe_event_file(const std::filesystem::path& path, EventFileInfoOptions options) {
  const EventFileFormat format = detect_event_file_format(path);
  check_topics_are_for_a_bag(format, options.events_topic, options.imu_topic, options.pose_topic);
  switch (format) {
    case EventFileFormat::aedat4: return describe_aedat4(path, options);
    case EventFileFormat::jaer_aedat: return io_detail::describe_jaer_aedat(path, options);
    case EventFileFormat::prophesee_raw: return io_detail::describe_prophesee(path, false, options);
    case EventFileFormat::prophesee_dat: return io_detail::describe_prophesee(path, true, options);
    case EventFileFormat::ros1_bag:
    case EventFileFormat::mcap:
    case EventFileFormat::ros2_sqlite: return io_detail::describe_bag(path, options);
    case EventFileFormat::text: break;
  }
  CsvEventReader reader(path, {.io_threads = options.io_threads});
  EventFileInfo info;
  info.format = reader.layout() == CsvEventReader::Layout::csv_microseconds ? "csv" : "txt";
  info.compression = "none";
  EventBuffer batch;
  int max_x = -1, max_y = -1;
  while (reader.read(batch)) {
    if (info.event_count == 0) info.first_t = batch.front().t;
    info.last_t = batch.back().t;
    info.event_count += static_cast<std::int64_t>(batch.size());
    for (const Event& e : batch) {
      max_x = std::max<int>(max_x, e.x);
      max_y = std::max<int>(max_y, e.y);
      info.on_count += e.polarity;
    }
  }
  info.resolution = cv::Size(max_x + 1, max_y + 1);
  return info;
}

std::string event_file_info_text(const std::string& file, const EventFileInfo& info) {
  std::string out;
  char line[512];
  const auto add = [&](const char* format, auto... values) {
    std::snprintf(line, sizeof line, format, values...);
    out += line;
  };
  const auto ll = [](std::int64_t v) { return static_cast<long long>(v); };
  add("file:        %s\n", file.c_str());
  add("format:      %s, compression %s\n", info.format.c_str(), info.compression.c_str());
  if (!info.device.empty()) add("device:      %.200s\n", info.device.c_str());
  if (!info.topics.empty()) {
    add("index:       %s\n", info.data_table ? "read from the bag" : "none: the bag was scanned");
    for (const auto& t : info.topics) {
      add("topic:       %.200s (%.200s)", t.name.c_str(), t.type.c_str());
      if (t.messages >= 0) add(", %lld messages", ll(t.messages));
      if (!t.role.empty()) add(", read as %s", t.role.c_str());
      out += '\n';
    }
    if (!info.time_source.empty()) add("times:       %.200s\n", info.time_source.c_str());
  } else if (info.format == "aedat4") {
    add("packets:     %lld (%s)\n", ll(info.packets),
        info.data_table ? "from the file data table" : "no data table: scanned");
    for (const auto& s : info.streams) {
      add("stream %d:    %s (%s)", s.id, s.name.c_str(), s.type.c_str());
      if (s.resolution.width > 0) add(" %dx%d", s.resolution.width, s.resolution.height);
      add(", %lld packets", ll(s.packets));
      if (s.elements >= 0) add(", %lld elements", ll(s.elements));
      out += '\n';
    }
  } else {
    out += "stream:      events\n";
  }
  add("resolution:  %dx%d (%s)\n", info.resolution.width, info.resolution.height,
      info.resolution_declared ? "declared" : "bounding box of events");
  if (info.on_count >= 0) {
    add("events:      %lld (%lld ON)\n", ll(info.event_count), ll(info.on_count));
  } else {
    add("events:      %lld\n", ll(info.event_count));
  }
  if (info.event_count > 0) {
    add("time:        %lld .. %lld us (%.6f s)\n", ll(info.first_t), ll(info.last_t), info.duration_s());
    add("mean rate:   %.3f MEPS\n", info.mean_meps());
  }
  if (info.format == "aedat4" || info.imu_samples > 0) add("imu samples: %lld\n", ll(info.imu_samples));
  if (info.pose_samples > 0) add("poses:       %lld\n", ll(info.pose_samples));
  if (info.range_samples > 0) add("ranges:      %lld\n", ll(info.range_samples));
  for (const auto& k : info.skipped) add("skipped:     %lld %s\n", ll(k.count), k.what.c_str());
  if (!info.salvaged.empty()) out += "salvaged:    " + info.salvaged + "\n";
  return out;
}

std::string event_file_info_json(const std::string& file, const EventFileInfo& info) {
  nlohmann::ordered_json j;
  j["file"] = file;
  j["format"] = info.format;
  j["compression"] = info.compression;
  j["device"] = info.device;
  j["data_table"] = info.data_table;
  j["packets"] = info.packets;
  j["width"] = info.resolution.width;
  j["height"] = info.resolution.height;
  j["resolution_declared"] = info.resolution_declared;
  j["events"] = info.event_count;
  j["on_events"] = info.on_count;
  j["first_t_us"] = info.first_t;
  j["last_t_us"] = info.last_t;
  j["duration_s"] = info.duration_s();
  j["mean_meps"] = info.mean_meps();
  j["imu_samples"] = info.imu_samples;
  j["pose_samples"] = info.pose_samples;
  j["range_samples"] = info.range_samples;
  j["time_source"] = info.time_source;
  j["salvaged"] = info.salvaged.empty() ? nlohmann::ordered_json() : nlohmann::ordered_json(info.salvaged);
  j["streams"] = nlohmann::ordered_json::array();
  for (const auto& s : info.streams) {
    j["streams"].push_back({{"id", s.id},
                            {"name", s.name},
                            {"type", s.type},
                            {"width", s.resolution.width},
                            {"height", s.resolution.height},
                            {"packets", s.packets},
                            {"elements", s.elements}});
  }
  j["topics"] = nlohmann::ordered_json::array();
  for (const auto& t : info.topics) {
    j["topics"].push_back({{"name", t.name}, {"type", t.type}, {"messages", t.messages}, {"role", t.role}});
  }
  j["skipped"] = nlohmann::ordered_json::array();
  for (const auto& k : info.skipped) j["skipped"].push_back({{"what", k.what}, {"count", k.count}});
  // Names from damaged files may hold any bytes: replace what is not UTF-8 rather than fail.
  return j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

}  // namespace evalt
