#include "mavlink_options.hpp"

#include <cstdio>
#include <string>

#include "commands.hpp"
#include "evalt/core/error.hpp"

namespace evalt::app {

void add_mavlink_output_options(CLI::App& cli, MavlinkOutputOptions& o) {
  cli.add_option("--mavlink-messages", o.messages, "distance-sensor, odometry or both")->capture_default_str();
  cli.add_option("--mavlink-sysid", o.system_id, "the vehicle's MAVLink system id")->capture_default_str();
  cli.add_option("--mavlink-compid", o.component_id, "evalt's MAVLink component id")->capture_default_str();
}

mavlink::AltitudeOutputConfig mavlink_output_config(const MavlinkOutputOptions& o) {
  check_range("--mavlink-sysid", o.system_id, 1, 255);
  check_range("--mavlink-compid", o.component_id, 1, 255);
  const std::string& m = o.messages;
  if (m != "distance-sensor" && m != "odometry" && m != "both")
    throw ConfigError("--mavlink-messages takes distance-sensor, odometry or both, not '" + m + "'");
  return {.distance_sensor = m != "odometry",
          .odometry = m != "distance-sensor",
          .system_id = static_cast<std::uint8_t>(o.system_id),
          .component_id = static_cast<std::uint8_t>(o.component_id)};
}

mavlink::AltitudeOutputConfig mavlink_output_config(const MavlinkOutputOptions& o, const CLI::App& cli,
                                                    bool have_tlog) {
  if (!have_tlog) {
    for (const char* flag : {"--mavlink-messages", "--mavlink-sysid", "--mavlink-compid"}) {
      if (cli.count(flag) > 0) throw ConfigError(std::string(flag) + " needs --tlog");
    }
  }
  return mavlink_output_config(o);
}

void print_mavlink_run(const FlightRun& run, const std::filesystem::path& tlog) {
  std::printf("mavlink    %lld frames to %s: %s, of %lld estimates\n", static_cast<long long>(run.mavlink_frames),
              tlog.string().c_str(), mavlink::sent_messages_text(run.mavlink_sent).c_str(),
              static_cast<long long>(run.mavlink_estimates));
  if (const std::string w = mavlink::tilt_warning(run.mavlink_tilted, run.mavlink_estimates); !w.empty())
    warn(tlog.string(), w);
}

}  // namespace evalt::app
