#include "evalt/io/bags/bag_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <system_error>
#include <utility>

#include "evalt/core/error.hpp"
#include "evalt/io/bags/evt3_packets.hpp"
#include "evalt/io/bags/mcap.hpp"
#include "evalt/io/bags/ros1_bag.hpp"
#include "evalt/io/bags/ros2_sqlite.hpp"

namespace evalt {

std::unique_ptr<BagContainer> open_bag_container(const std::filesystem::path& path, bool salvage) {
  std::error_code ec;
  // A rosbag2 bag is a folder: its metadata.yaml and .db3 files.
  if (std::filesystem::is_directory(path, ec)) return std::make_unique<Ros2SqliteBag>(path);
  std::uint8_t head[16] = {};
  std::size_t got = 0;
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    got = std::fread(head, 1, sizeof head, f);
    std::fclose(f);
  }
  const std::span<const std::uint8_t> bytes(head, got);
  if (Ros1Bag::recognises(bytes)) return std::make_unique<Ros1Bag>(path, Ros1BagConfig{.salvage = salvage});
  if (got >= 8 && std::memcmp(head, "\x89MCAP0\r\n", 8) == 0)
    return std::make_unique<McapFile>(path, McapFileConfig{.salvage = salvage});
  if (got >= 16 && std::memcmp(head, "SQLite format 3", 16) == 0) return std::make_unique<Ros2SqliteBag>(path);
  // Opening it as what its name says gives the error that says what is wrong (missing, damaged).
  const std::string ext = path.extension().string();
  if (ext == ".mcap" || ext == ".MCAP") return std::make_unique<McapFile>(path, McapFileConfig{.salvage = salvage});
  if (ext == ".db3" || ext == ".DB3") return std::make_unique<Ros2SqliteBag>(path);
  return std::make_unique<Ros1Bag>(path, Ros1BagConfig{.salvage = salvage});
}

BagReader::BagReader(const std::filesystem::path& path, Config config)
    : BagReader(open_bag_container(path, config.salvage), path.string(), std::move(config)) {}

BagReader::BagReader(std::unique_ptr<BagContainer> container, std::string source, Config config)
    : container_(std::move(container)), source_(std::move(source)), config_(std::move(config)) {
  if (!config_.packet_decoders.evt3) config_.packet_decoders.evt3 = make_evt3_packet_decoder(source_ + " (its EVT3 stream)");
  choose_topics();
  if (events_) {
    // The first event message that declares a size declares the sensor's (a driver may publish
    // empty messages, 0x0, before the camera is up).
    const std::size_t topic = *events_;
    container_->select({&topic, 1});
    BagMessage message;
    EventBuffer scratch;
    while (resolution_.width == 0 && container_->next(message)) {
      MessageCursor cursor(message.payload, container_->serialization(), source_of(message), message.offset);
      scratch.clear();
      const EventMessageInfo info = decode_event_message(events_type_, cursor, scratch, config_.packet_decoders);
      if (info.width == 0 || info.height == 0) continue;
      resolution_ = cv::Size(static_cast<int>(std::min<std::uint32_t>(info.width, 65536)),
                             static_cast<int>(std::min<std::uint32_t>(info.height, 65536)));
    }
  }
  rewind();
}

BagReader::~BagReader() = default;

const std::string& BagReader::source_of(const BagMessage& message) {
  if (message.offset >= 0 || message.location.empty()) return source_;
  located_.assign(source_).append(" (").append(message.location).append(")");
  return located_;
}

void BagReader::choose_topics() {
  const auto& topics = container_->topics();
  auto choose = [&](const std::string& wanted, bool (*fits)(RosMessageType), const char* what, const char* option,
                    RosMessageType* type) -> std::optional<std::size_t> {
    if (!wanted.empty()) {
      for (std::size_t i = 0; i < topics.size(); ++i) {
        if (topics[i].name != wanted) continue;
        const RosTypeMatch match = match_message_type(topics[i]);
        if (!match.refusal.empty()) throw InputError(source_, "topic " + wanted + ": " + match.refusal);
        if (!fits(match.type))
          throw ConfigError("topic " + wanted + " is of type " + topics[i].type + ", which is not read as " + what);
        if (type) *type = match.type;
        return i;
      }
      std::string all;
      for (const BagTopic& t : topics) all += (all.empty() ? "" : ", ") + t.name;
      throw ConfigError("no topic " + wanted + " in " + source_ + " (its topics: " + (all.empty() ? "none" : all) +
                        ")");
    }
    std::vector<std::size_t> candidates;
    for (std::size_t i = 0; i < topics.size(); ++i)
      if (fits(match_message_type(topics[i]).type)) candidates.push_back(i);
    if (candidates.empty()) return std::nullopt;
    if (candidates.size() > 1) {
      std::string list;
      for (const std::size_t i : candidates)
        list += (list.empty() ? "" : ", ") + topics[i].name + " (" + topics[i].type + ")";
      throw ConfigError(std::string(source_) + " has " + std::to_string(candidates.size()) + " " + what +
                        " topics: " + list + "; choose one with " + option);
    }
    if (type) *type = match_message_type(topics[candidates[0]]).type;
    return candidates[0];
  };
  events_ = choose(config_.events_topic, is_event_type, "events", "--events-topic (events_topic)", &events_type_);
  imu_ = choose(
      config_.imu_topic, [](RosMessageType t) { return t == RosMessageType::imu; }, "IMU", "--imu-topic (imu_topic)",
      nullptr);
  pose_ = choose(config_.pose_topic, is_pose_type, "pose", "--pose-topic (pose_topic)", &pose_type_);
  range_ = choose(
      config_.range_topic, [](RosMessageType t) { return t == RosMessageType::range; }, "range",
      "--range-topic (range_topic)", nullptr);
}

void BagReader::rewind() {
  if (events_) {
    const std::size_t topic = *events_;
    container_->select({&topic, 1});
  } else {
    container_->select({});
  }
  pending_.clear();
  emitted_up_to_ = INT64_MIN;
  if (config_.packet_decoders.evt3) config_.packet_decoders.evt3->reset();
}

void BagReader::decode_next(EventBuffer& out, const BagMessage& message) {
  out.clear();
  MessageCursor cursor(message.payload, container_->serialization(), source_of(message), message.offset);
  const EventMessageInfo info = decode_event_message(events_type_, cursor, out, config_.packet_decoders);
  if (!out.empty() &&
      (static_cast<int>(info.width) != resolution_.width || static_cast<int>(info.height) != resolution_.height))
    throw InputError(source_, InputError::Unit::byte, message.offset,
                     "event message declares a " + std::to_string(info.width) + "x" + std::to_string(info.height) +
                         " sensor, the first one " + std::to_string(resolution_.width) + "x" +
                         std::to_string(resolution_.height));
}

bool BagReader::read(EventBuffer& batch) {
  batch.clear();
  BagMessage message;
  for (;;) {
    if (!events_ || !container_->next(message)) {
      if (pending_.empty()) return false;
      batch.swap(pending_);
      pending_.clear();
      emitted_up_to_ = batch.back().t;
      return true;
    }
    decode_next(incoming_, message);
    if (incoming_.empty()) continue;
    const std::int64_t start = incoming_.front().t;
    if (start < emitted_up_to_)
      throw InputError(source_, InputError::Unit::byte, message.offset,
                       "event message starts at " + std::to_string(start) + " us, before " +
                           std::to_string(emitted_up_to_) +
                           " us of an earlier message: out of time order by more than one message");
    if (pending_.empty() || start >= pending_.back().t) {
      // In order: the held message goes out, this one is held.
      batch.swap(pending_);
      pending_.swap(incoming_);
    } else {
      // Overlapping the held message: merged, and what comes before this message's start goes out.
      merged_.resize(pending_.size() + incoming_.size());
      std::merge(pending_.begin(), pending_.end(), incoming_.begin(), incoming_.end(), merged_.begin(),
                 [](const Event& a, const Event& b) { return a.t < b.t; });
      const auto cut = std::lower_bound(merged_.begin(), merged_.end(), start,
                                        [](const Event& e, std::int64_t t) { return e.t < t; });
      batch.assign(merged_.begin(), cut);
      pending_.assign(cut, merged_.end());
    }
    if (!batch.empty()) {
      emitted_up_to_ = batch.back().t;
      return true;
    }
  }
}

template <class Sample, class Decode>
std::vector<Sample> BagReader::read_samples(std::optional<std::size_t> topic, Decode decode) {
  std::vector<Sample> samples;
  if (!topic) return samples;
  const std::size_t t = *topic;
  container_->select({&t, 1});
  BagMessage message;
  while (container_->next(message)) {
    MessageCursor cursor(message.payload, container_->serialization(), source_of(message), message.offset);
    MessageTime time{.record_time_us = message.record_time_ns / 1000};
    Sample s = decode(cursor, time);
    ++(time.fell_back ? fell_back_ : stamped_);
    if (samples.empty() || s.t >= samples.back().t) {
      samples.push_back(s);
    } else if (samples.size() >= 2 && s.t < samples[samples.size() - 2].t) {
      throw InputError(source_, InputError::Unit::byte, message.offset,
                       "sample at " + std::to_string(s.t) + " us is out of time order by more than one message");
    } else {
      samples.insert(samples.end() - 1, s);
    }
  }
  rewind();
  return samples;
}

std::vector<ImuSample> BagReader::imu() {
  return read_samples<ImuSample>(imu_, [](MessageCursor& c, MessageTime& time) {
    ImuSample s = decode_imu(c, time);
    if (const std::string why = implausible(s); !why.empty()) c.fail("IMU sample: " + why);
    return s;
  });
}

std::vector<PoseSample> BagReader::poses() {
  return read_samples<PoseSample>(pose_, [this](MessageCursor& c, MessageTime& time) {
    const PoseSample s = decode_pose(pose_type_, c, time);
    // A pose must be a place and a rotation: NaN, or a quaternion far from unit length (the
    // zeros of an unset message), is no pose.
    const double q = std::sqrt(s.qx * s.qx + s.qy * s.qy + s.qz * s.qz + s.qw * s.qw);
    if (!std::isfinite(s.px) || !std::isfinite(s.py) || !std::isfinite(s.pz)) c.fail("pose: a position that is not finite");
    if (!(q > 0.9 && q < 1.1)) c.fail("pose: its quaternion has length " + number_text(q) + ", not 1");
    return s;
  });
}

std::vector<RangeSample> BagReader::ranges() {
  return read_samples<RangeSample>(range_, [](MessageCursor& c, MessageTime& time) {
    const RangeSample s = decode_range(c, time);
    // REP 117 gives out of range as +-Inf; NaN is no reading.
    if (std::isnan(s.range)) c.fail("range: NaN");
    return s;
  });
}

BagSummary BagReader::summarize() {
  BagSummary s;
  s.format = std::string(container_->format());
  s.compression = container_->compression();
  s.indexed = container_->indexed();
  s.topics = container_->topics();
  const auto name = [&](std::optional<std::size_t> t) { return t ? s.topics[*t].name : std::string(); };
  s.events_topic = name(events_), s.imu_topic = name(imu_), s.pose_topic = name(pose_), s.range_topic = name(range_);
  s.resolution = resolution_;
  rewind();
  EventBuffer batch;
  while (read(batch)) {
    if (s.events == 0) s.first_t = batch.front().t;
    s.events += static_cast<std::int64_t>(batch.size());
    s.last_t = batch.back().t;
  }
  s.imu_samples = static_cast<std::int64_t>(imu().size());
  s.poses = static_cast<std::int64_t>(poses().size());
  s.ranges = static_cast<std::int64_t>(ranges().size());
  s.time_source = time_source();
  rewind();
  return s;
}

std::string bag_summary_text(const BagSummary& s) {
  std::string out = "format: " + s.format + "\ncompression: " + s.compression +
                    "\nindex: " + (s.indexed ? "read from the file" : "rebuilt by a scan (the index is missing)") +
                    "\n";
  out += "topics:\n";
  for (const BagTopic& t : s.topics)
    out += "  " + t.name + " (" + t.type + "): " + (t.messages < 0 ? std::string("?") : std::to_string(t.messages)) +
           " messages\n";
  auto stream = [&](const char* what, const std::string& topic, std::int64_t n) {
    out += std::string(what) + ": " + (topic.empty() ? std::string("none") : topic + ", " + std::to_string(n)) + "\n";
  };
  stream("events", s.events_topic, s.events);
  if (s.events > 0) {
    out += "resolution: " + std::to_string(s.resolution.width) + "x" + std::to_string(s.resolution.height) + "\n";
    out += "events span: " + std::to_string(s.first_t) + " .. " + std::to_string(s.last_t) + " us\n";
  }
  stream("imu", s.imu_topic, s.imu_samples);
  stream("poses", s.pose_topic, s.poses);
  stream("ranges", s.range_topic, s.ranges);
  out += "sample times: " + s.time_source + "\n";
  return out;
}

std::string BagReader::time_source() const {
  if (fell_back_ == 0) return "header stamp";
  if (stamped_ == 0) return "record time";
  return "header stamp (record time for " + std::to_string(fell_back_) + " messages whose stamp is zero)";
}

}  // namespace evalt
