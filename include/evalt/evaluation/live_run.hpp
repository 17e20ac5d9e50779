#pragma once
/// @file
/// The pipeline live, as on the aircraft: events from a camera on the network, or replayed at
/// wall-clock pace, the autopilot
/// over a MAVLink link (its clock by TIMESYNC, its telemetry and IMU in, the estimate out),
/// and what it costs: the latency from a slice's end to its estimate on the wire.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "evalt/core/event_source.hpp"
#include "evalt/geometry/camera_model.hpp"
#include "evalt/io/flights/flight_folder.hpp"
#include "evalt/mavlink/altitude_output.hpp"
#include "evalt/mavlink/udp_link.hpp"
#include "evalt/pipeline/pipeline_config.hpp"

namespace evalt {

/// run_live's parameters.
struct LiveRunOptions {
  double speed = 1;  ///< events replayed at this many times their own pace, (0, 100]
  mavlink::AltitudeOutputConfig output = {};
  /// The trace CSV and a `.tlog` of what was sent, as `evalt run` writes them; empty: none.
  std::filesystem::path trace_csv, tlog;
  /// `sensors.telemetry_hold_us` for the run when the config leaves it 0: a slice takes the
  /// newest attitude and airspeed rather than wait up to a telemetry period for the next.
  std::int64_t telemetry_hold_us = 25'000;
  /// Send SYSTEM_TIME with the replay's clock once a second (for a simulated autopilot that
  /// plays the same flight). Off by default: an autopilot without GPS may set its date from it.
  bool announce_replay_clock = false;
  /// How long to wait for the autopilot to answer TIMESYNC before giving up, s.
  double sync_timeout_s = 10;
  /// Set (by a signal handler) to stop: the run finishes what it has and returns.
  const std::atomic<bool>* stop = nullptr;
};

/// What a live run did.
struct LiveRunSummary {
  std::int64_t events = 0, slices = 0;
  std::int64_t estimates = 0;  ///< given to the output; `sent` says what of them went out
  /// Of the estimates, those that sent no DISTANCE_SENSOR: the tilt was beyond 60 degrees.
  std::int64_t tilted = 0;
  mavlink::SentMessages sent;  ///< the frames the socket took, by message
  std::int64_t slices_without_sensors = 0;  ///< no IMU or no telemetry for them (a silent autopilot)
  std::int64_t frames_sent = 0, send_failures = 0;
  std::int64_t frames_received = 0, bad_checksums = 0;
  std::int64_t imu_samples = 0, telemetry_samples = 0;
  std::int64_t samples_dropped = 0;  ///< out of order on our clock, or with an impossible time
  /// Samples dropped for a value beyond `SampleLimits` (`mavlink::AutopilotInput`), and why the
  /// first was.
  std::int64_t implausible_samples = 0;
  std::string first_implausible;
  /// `udpin:` only: datagrams from addresses other than the autopilot's, ignored, and the good
  /// MAVLink frames among them (`mavlink::UdpLink`).
  std::int64_t ignored_datagrams = 0, ignored_frames = 0;
  /// From a slice's end (when its last event was due, at the replay's pace) to its estimate
  /// handed to the socket, ms.
  double latency_p50_ms = 0, latency_p99_ms = 0, latency_max_ms = 0;
  /// The same less the slice's own processing (`SliceResult::process_ms`): the waits for the
  /// sensors and the link's cost, ms.
  double beyond_processing_p50_ms = 0, beyond_processing_p99_ms = 0;
  double estimates_per_s = 0;  ///< over the replay's wall time
  double wall_s = 0;
  std::int64_t clock_offset_ns = 0, clock_round_trip_ns = 0;  ///< the autopilot's clock minus ours
  bool stopped = false;                                       ///< by `LiveRunOptions::stop`
};

/// Replays `events` live through the pipeline against the autopilot on `link`. First it sends
/// HEARTBEAT and TIMESYNC every 100 ms until the autopilot answers (else `InputError` naming
/// the link), then the events at their pace (and, when asked, SYSTEM_TIME with the replay's
/// clock); IMU and telemetry samples are put
/// on the events' clock through TIMESYNC's offset. Throws what the sources and the pipeline
/// throw.
LiveRunSummary run_live(const CameraModel& camera, EventSource& events, mavlink::UdpLink& link,
                        const PipelineConfig& config, const LiveRunOptions& options);

/// As above for events that arrive in real time (a camera on the network, `Aedat4NetworkSource`):
/// read only once the autopilot has answered (a network source connects on its first read), and
/// handed on as they come, their clock put on ours by the first packet (its last event taken to
/// have happened when it arrived: the latencies leave its delay out). `options.speed` must be 1.
LiveRunSummary run_live(const CameraModel& camera, RealTimeEventSource& events, mavlink::UdpLink& link,
                        const PipelineConfig& config, const LiveRunOptions& options);

/// `evalt live`'s files: the flight folder's (empty: none), each of `given`'s events, camera
/// and config in place of the folder's. Only those three are used live: the autopilot sends
/// the sensors. Throws `InputError` for a bad folder and `ConfigError` when the events or the
/// camera is missing from both.
FlightFiles live_flight_files(const std::filesystem::path& folder, const FlightFiles& given);

/// What a live run reads before it starts.
struct LiveInputs {
  CameraModel camera;
  PipelineConfig config;
  /// The events, one of the two: a camera's network stream, which plays at its own pace, or a
  /// file replayed at `LiveRunOptions::speed`.
  std::unique_ptr<RealTimeEventSource> stream = nullptr;
  std::unique_ptr<EventSource> file = nullptr;
};

/// Reads `files`' camera and config (`read_run_config` with `threads`) and opens the events:
/// a DV network stream when `files.events` is an address (`tcp:HOST:PORT` or `unix:PATH`;
/// it connects on its first read, and must be the camera file's sensor), else the file.
/// Throws `ConfigError` when `speed` is not 1 for a network stream, else what the readers
/// throw (`InputError`, `ConfigError`).
LiveInputs open_live_inputs(const FlightFiles& files, int threads, double speed);

/// `run_live` on the inputs' events, a stream or a file.
LiveRunSummary run_live(LiveInputs& inputs, mavlink::UdpLink& link, const LiveRunOptions& options);

/// What `evalt live` prints of a run against the autopilot at `autopilot` (its address): three
/// lines, each ending in a newline: the counts and the estimates' rate; the latencies (ms);
/// the autopilot's side (frames, samples, its clock's offset and round trip).
std::string live_summary_text(const LiveRunSummary& summary, const std::string& autopilot);

/// The warnings a run deserves, one line each: the autopilot left too many slices without
/// IMU or telemetry (it may not stream HIGHRES_IMU, ATTITUDE and VFR_HUD; one or two slices at
/// the ends of a flight, or one in 50, are normal), samples were dropped as beyond the physical
/// limits, estimates sent no DISTANCE_SENSOR (tilt), or valid frames came from another address.
std::vector<std::string> live_warnings(const LiveRunSummary& summary);

}  // namespace evalt
