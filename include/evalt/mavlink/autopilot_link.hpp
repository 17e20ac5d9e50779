#pragma once
/// @file
/// What a companion computer needs of the autopilot besides its own output: the autopilot's
/// clock (TIMESYNC, both ways) and its telemetry and IMU as evalt's samples.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "evalt/core/samples.hpp"
#include "evalt/mavlink/frame.hpp"
#include "evalt/mavlink/messages.hpp"

namespace evalt::mavlink {

/// TIMESYNC as the protocol defines it: a request carries the sender's clock in `ts1` and
/// `tc1` = 0; the answer echoes `ts1` and puts the responder's clock in `tc1` (nanoseconds).
/// The autopilot's offset is estimated from the answers to our requests: of the last 64 (a
/// minute at one a second, short enough to follow the clocks' drift), the one with the shortest
/// round trip wins, since its error is at most half its round trip.
class ClockSync {
public:
  ClockSync(std::uint8_t system_id, std::uint8_t component_id) : system_id_(system_id), component_id_(component_id) {}

  /// A request stamped `local_ns`.
  Timesync request(std::int64_t local_ns) const noexcept;
  /// A TIMESYNC from `from` received at `local_ns`: an answer to one of our requests updates
  /// the offset (and gives nothing back); a request gets the answer to send.
  std::optional<Timesync> on_timesync(const Timesync& message, const FrameHeader& from, std::int64_t local_ns);

  bool synced() const noexcept { return kept_ > 0; }
  /// The autopilot's clock minus ours, ns; 0 before `synced()`.
  std::int64_t offset_ns() const noexcept { return kept_ > 0 ? recent_[best_].offset_ns : 0; }
  /// The round trip of the answer the offset comes from, ns.
  std::int64_t round_trip_ns() const noexcept { return kept_ > 0 ? recent_[best_].round_trip_ns : 0; }
  int answers() const noexcept { return answers_; }
  /// Times the kept answers were dropped because a new one disagreed by more than 10 ms and
  /// both round trips (the autopilot rebooted, or its clock jumped).
  int resets() const noexcept { return resets_; }

private:
  struct Answer {
    std::int64_t offset_ns, round_trip_ns;
  };
  std::uint8_t system_id_, component_id_;
  std::array<Answer, 64> recent_{};
  std::size_t kept_ = 0, next_ = 0, best_ = 0;
  int answers_ = 0, resets_ = 0;
};

/// The autopilot's telemetry and IMU from its messages, on the autopilot's clock (us since its
/// boot): each ATTITUDE makes a telemetry sample with the latest VFR_HUD's airspeed and ground
/// speed and, when one came within 0.5 s, LOCAL_POSITION_NED's ground velocity; each
/// HIGHRES_IMU makes an IMU sample (the autopilot's body frame, forward-right-down: the camera
/// file's `R_cam_imu` rotates it). Only frames of the autopilot itself count (system
/// `system_id`, component `component_id`). A sample with a value beyond `SampleLimits` (a roll
/// of 1e30 rad, a gyro at 1e6 rad/s) is damage, not a flight: it is dropped and counted.
class AutopilotInput {
public:
  AutopilotInput(std::uint8_t system_id, std::uint8_t component_id = values::comp_id_autopilot)
      : system_id_(system_id), component_id_(component_id) {}

  struct Samples {
    std::optional<ImuSample> imu;
    std::optional<TelemetrySample> telemetry;
  };
  Samples on_frame(const Frame& frame);
  /// Telemetry samples held back because no VFR_HUD had come yet.
  std::int64_t without_airspeed() const noexcept { return without_airspeed_; }
  /// Samples dropped for a value beyond `SampleLimits`, and why the first was (`implausible`).
  std::int64_t implausible() const noexcept { return implausible_; }
  const std::string& first_implausible() const noexcept { return first_implausible_; }

private:
  /// True (and counted) when `sample` is beyond the limits.
  template <class Sample>
  bool refused(const Sample& sample);

  std::uint8_t system_id_, component_id_;
  std::int64_t implausible_ = 0;
  std::string first_implausible_;
  std::optional<VfrHud> hud_;
  std::optional<LocalPositionNed> position_;
  std::int64_t without_airspeed_ = 0;
};

}  // namespace evalt::mavlink
