#include "ulog_options.hpp"

#include <cmath>
#include <string>

#include "commands.hpp"
#include "evalt/core/error.hpp"

namespace evalt::app {

void add_ulog_options(CLI::App& cli, UlogOptions& o) {
  UlogMapping& m = o.mapping;
  cli.add_option("--instance", m.instance, "ULog: the multi-instance id of every topic read")->capture_default_str();
  cli.add_option("--imu-topic", m.imu_topic,
                 "ULog: sensor_combined or vehicle_angular_velocity; without a PX4 log, a ROS bag's IMU topic")
      ->capture_default_str();
  cli.add_option("--attitude-topic", m.attitude_topic, "ULog: quaternion q[4], body FRD to NED")->capture_default_str();
  cli.add_option("--airspeed-topic", m.airspeed_topic, "ULog: the airspeed's topic")->capture_default_str();
  cli.add_option("--airspeed-field", m.airspeed_field, "ULog: the airspeed's field")->capture_default_str();
  cli.add_option("--groundspeed-topic", m.groundspeed_topic, "ULog: vx, vy give the ground speed")
      ->capture_default_str();
  cli.add_option("--gps-topic", m.gps_topic, "ULog: fix_type, alt and time_utc_usec (RTK truth, GPS time)")
      ->capture_default_str();
  cli.add_option("--home-topic", m.home_topic, "ULog: alt, the ground's altitude for RTK truth")->capture_default_str();
  cli.add_option("--lidar-topic", m.lidar_topic, "ULog: current_distance, the lidar's truth")->capture_default_str();
  cli.add_option("--gyro-bias-topic", m.gyro_bias_topic,
                 "ULog: gyro_bias, the EKF's, subtracted from sensor_combined's rates (none: nothing subtracted)")
      ->capture_default_str();
  cli.add_option("--truth", o.truth, "ULog: ground truth from auto, rtk, lidar or none")->capture_default_str();
  cli.add_option("--min-rtk-fix", m.min_rtk_fix, "ULog: the least GPS fix type taken as RTK (5 float, 6 fixed)")
      ->capture_default_str();
  cli.add_option("--max-gap-s", o.max_gap_s, "ULog: airspeed and ground speed are interpolated across gaps up to this")
      ->capture_default_str();
  cli.add_option("--ground-alt-m", o.ground_alt_m,
                 "ULog: the ground's altitude above mean sea level for RTK truth (default: home_position)");
}

UlogMapping ulog_mapping(const UlogOptions& o, const CLI::App& cli, bool have_log) {
  if (!have_log) {
    // Without a log, --imu-topic names a ROS bag's topic: the bag's reader checks it.
    for (const char* name : {"--instance", "--attitude-topic", "--airspeed-topic", "--airspeed-field",
                             "--groundspeed-topic", "--gps-topic", "--home-topic", "--lidar-topic",
                             "--gyro-bias-topic", "--truth", "--min-rtk-fix", "--ground-alt-m", "--max-gap-s"}) {
      if (cli.count(name) > 0) throw ConfigError(std::string(name) + " is for a PX4 log, and none is given");
    }
  }
  UlogMapping mapping = o.mapping;
  mapping.truth = [&] {
    for (const auto t :
         {UlogTruthSource::automatic, UlogTruthSource::rtk, UlogTruthSource::lidar, UlogTruthSource::none}) {
      if (o.truth == to_string(t) || (o.truth == "auto" && t == UlogTruthSource::automatic)) return t;
    }
    throw ConfigError("--truth must be auto, rtk, lidar or none, not '" + o.truth + "'");
  }();
  check_range("--instance", mapping.instance, 0, 255);
  check_range("--min-rtk-fix", mapping.min_rtk_fix, 0, 255);
  for (const auto* topic :
       {&mapping.imu_topic, &mapping.attitude_topic, &mapping.airspeed_topic, &mapping.airspeed_field,
        &mapping.groundspeed_topic, &mapping.gps_topic, &mapping.home_topic, &mapping.lidar_topic,
        &mapping.gyro_bias_topic}) {
    if (topic->empty()) throw ConfigError("a ULog topic or field name must not be empty");
  }
  if (mapping.gyro_bias_topic == "none") mapping.gyro_bias_topic.clear();
  check_range("--max-gap-s", o.max_gap_s, 0, 3600);
  mapping.max_gap_us = std::llround(o.max_gap_s * 1e6);
  if (cli.count("--ground-alt-m") > 0) {
    check_range("--ground-alt-m", o.ground_alt_m, -1e4, 1e5);
    mapping.ground_alt_m = o.ground_alt_m;
  }
  return mapping;
}

}  // namespace evalt::app
