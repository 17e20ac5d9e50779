#pragma once
/// @file
/// Events, IMU, poses and ranges from a robotics recording (a ROS 1 bag; MCAP and ROS 2 db3
/// through the same `BagContainer`), decoded by `ros_messages.hpp`.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "evalt/core/event_source.hpp"
#include "evalt/core/samples.hpp"
#include "evalt/io/bags/bag_container.hpp"
#include "evalt/io/bags/ros_messages.hpp"

namespace evalt {

/// Opens a recording by what its first bytes say it is: a ROS 1 bag (`#ROSBAG V2.0`), an MCAP
/// file, a ROS 2 SQLite `.db3` file, or (a folder) a rosbag2 bag folder. Anything else is
/// opened as a ROS 1 bag, whose `InputError` says what is wrong with it.
std::unique_ptr<BagContainer> open_bag_container(const std::filesystem::path& path, bool salvage = false);

/// BagReader's parameters.
struct BagReaderConfig {
  /// Each stream's topic by name ("/dvs/events"); empty: the one topic of a type that stream
  /// reads, when there is exactly one (two or more: a `ConfigError` listing them).
  std::string events_topic =
      {};                       ///< dvs_msgs/EventArray, prophesee_event_msgs/EventArray, event_camera_msgs/EventPacket
  std::string imu_topic = {};   ///< sensor_msgs/Imu
  std::string pose_topic = {};  ///< geometry_msgs/PoseStamped, TransformStamped, nav_msgs/Odometry
  std::string range_topic = {};  ///< sensor_msgs/Range
  /// Read what is whole of a damaged or cut recording (see `Ros1BagConfig::salvage`).
  bool salvage = false;
  /// The codecs of encoded EventPackets this module does not hold. Empty: EVT3 through
  /// `make_evt3_packet_decoder`.
  PacketDecoders packet_decoders = {};
};

/// What `BagReader::summarize` found in one pass over the recording.
struct BagSummary {
  std::string format, compression;
  bool indexed = false;
  std::vector<BagTopic> topics;
  std::string events_topic, imu_topic, pose_topic, range_topic;  ///< empty: none
  cv::Size resolution{0, 0};
  std::int64_t events = 0;
  std::int64_t first_t = 0, last_t = 0;  ///< of the events, microseconds
  std::int64_t imu_samples = 0, poses = 0, ranges = 0;
  std::string time_source;
};

/// The summary as `evalt info` prints it: one `name: value` line each.
std::string bag_summary_text(const BagSummary& summary);

/// The events of a recording as an `EventSource`, in time order, and its other sensor streams.
///
/// Each event keeps its own time (`ts`); IMU, poses and ranges take their header stamp, or the
/// record time where a publisher left the stamp zero. Messages of one topic may be out of
/// order by one message (their events are merged); further back is an `InputError` naming the
/// message's byte offset. Events outside the declared sensor, a sensor size that changes, and
/// events going back in time inside one message are `InputError`s.
class BagReader final : public EventSource {
public:
  using Config = BagReaderConfig;

  /// Opens the recording and chooses its topics. Throws `InputError` and `ConfigError`.
  explicit BagReader(const std::filesystem::path& path, Config config = {});
  /// Reads a container opened elsewhere; `source` names it in errors.
  BagReader(std::unique_ptr<BagContainer> container, std::string source, Config config = {});
  ~BagReader() override;

  /// The next message's worth of events (held back one message for ordering); false at the end.
  bool read(EventBuffer& batch) override;
  /// Back to the first event.
  void rewind();

  /// The sensor size the event messages declare; 0x0 without event messages.
  cv::Size resolution() const noexcept { return resolution_; }
  /// Every sample of the stream's topic (empty without one), in time order: each a pass over
  /// the recording.
  std::vector<ImuSample> imu();
  std::vector<PoseSample> poses();
  std::vector<RangeSample> ranges();
  /// One pass over every stream: counts and the events' time span.
  BagSummary summarize();

  const BagContainer& container() const noexcept { return *container_; }
  const std::vector<BagTopic>& topics() const noexcept { return container_->topics(); }
  /// The chosen topics, as indices into `topics()`.
  std::optional<std::size_t> events_topic() const noexcept { return events_; }
  std::optional<std::size_t> imu_topic() const noexcept { return imu_; }
  std::optional<std::size_t> pose_topic() const noexcept { return pose_; }
  std::optional<std::size_t> range_topic() const noexcept { return range_; }
  /// Where the samples' times came from, so far: "header stamp", "record time", or "header
  /// stamp (record time for N messages whose stamp is zero)".
  std::string time_source() const;

private:
  void choose_topics();
  /// The source to name in a message's errors: the file, and where in it when the message has
  /// no byte offset.
  const std::string& source_of(const BagMessage& message);
  void decode_next(EventBuffer& out, const BagMessage& message);
  template <class Sample, class Decode>
  std::vector<Sample> read_samples(std::optional<std::size_t> topic, Decode decode);

  std::unique_ptr<BagContainer> container_;
  std::string source_, located_;
  Config config_;
  std::optional<std::size_t> events_, imu_, pose_, range_;
  RosMessageType events_type_ = RosMessageType::unknown, pose_type_ = RosMessageType::unknown;
  cv::Size resolution_{0, 0};
  EventBuffer pending_, incoming_, merged_;
  std::int64_t emitted_up_to_ = INT64_MIN;
  std::int64_t stamped_ = 0, fell_back_ = 0;
};

}  // namespace evalt
