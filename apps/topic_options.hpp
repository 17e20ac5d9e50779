#pragma once
// The ROS bag topics' options, shared by `info`, `convert` and `run`. `--imu-topic` is also the
// PX4 log's (ulog_options.hpp): it names the bag's topic where no PX4 log is read.

#include <string>

#include <CLI/CLI.hpp>

namespace evalt::app {

struct TopicOptions {
  std::string events, imu, pose;
};

/// Adds `--events-topic` and `--pose-topic`, and `--imu-topic` when `with_imu` (a command
/// without the PX4 log's options).
inline void add_topic_options(CLI::App& cli, TopicOptions& t, bool with_imu) {
  cli.add_option("--events-topic", t.events,
                 "ROS bag: the events' topic (default: the one dvs_msgs, prophesee_event_msgs or event_camera_msgs topic)");
  if (with_imu) cli.add_option("--imu-topic", t.imu, "ROS bag: the IMU's topic (default: the one sensor_msgs/Imu topic)");
  cli.add_option("--pose-topic", t.pose,
                 "ROS bag: the poses' topic (default: the one PoseStamped, TransformStamped or Odometry topic)");
}

}  // namespace evalt::app
