#include "evalt/evaluation/live_run.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "evalt/core/error.hpp"
#include "evalt/evaluation/flight_run.hpp"
#include "evalt/evaluation/trace.hpp"
#include "evalt/io/events/aedat4_stream.hpp"
#include "evalt/io/calibration/camera_yaml.hpp"
#include "evalt/io/events/event_file.hpp"
#include "evalt/mavlink/autopilot_link.hpp"
#include "evalt/mavlink/tlog.hpp"
#include "evalt/pipeline/pipeline.hpp"

namespace evalt {
namespace {

using namespace std::chrono_literals;
namespace mv = mavlink;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
}

/// The autopilot's samples not yet in the pipeline (on its clock), and the last time pushed.
template <class Sample>
struct Pending {
  std::vector<Sample> samples;
  std::int64_t last_pushed = INT64_MIN;
};

/// `live_source` is `events` when the events arrive in real time (then they are handed on as
/// they come), else null (then they are replayed at `options.speed`).
LiveRunSummary run(const CameraModel& camera, EventSource& events, RealTimeEventSource* live_source, mv::UdpLink& link,
                   const PipelineConfig& config, const LiveRunOptions& options) {
  if (!(options.speed > 0 && options.speed <= 100)) throw ConfigError("live: the speed must be in (0, 100]");
  if (live_source != nullptr && options.speed != 1)
    throw ConfigError("live: a stream that arrives in real time plays at its own pace (speed 1)");
  if (!(options.sync_timeout_s > 0 && options.sync_timeout_s <= 3600))
    throw ConfigError("live: the sync timeout must be in (0, 3600] s");
  const double speed = options.speed;
  LiveRunSummary s;
  mv::AltitudeOutput output(options.output);
  mv::ClockSync sync(options.output.system_id, options.output.component_id);
  mv::AutopilotInput input(options.output.system_id);
  mv::FrameParser parser(mv::crc_extra_of);
  std::optional<mv::TlogWriter> tlog;
  if (!options.tlog.empty()) tlog.emplace(options.tlog);
  std::optional<TraceCsvWriter> trace;
  if (!options.trace_csv.empty()) trace.emplace(options.trace_csv, false, sheds(config));

  // The link is shared with the pipeline's callback, which runs on its worker thread when
  // accumulation goes beside flow.
  std::mutex link_mutex;
  bool replaying = false;
  std::int64_t wall_start_ns = 0, t0_us = 0;
  const auto to_local_ns = [&](std::int64_t event_us) {
    return wall_start_ns + static_cast<std::int64_t>(std::llround(static_cast<double>(event_us - t0_us) * 1e3 / speed));
  };
  const auto to_event_us = [&](std::int64_t local_ns) {
    return t0_us + static_cast<std::int64_t>(std::llround(static_cast<double>(local_ns - wall_start_ns) * speed / 1e3));
  };
  const auto send = [&](std::int64_t t_us, std::span<const std::uint8_t> frame) {
    if (link.send(frame)) {
      ++s.frames_sent;
      s.sent.add(frame);
    }
    if (tlog) tlog->write(t_us, frame);
  };
  const auto event_now = [&] { return replaying ? to_event_us(now_ns()) : 0; };

  std::vector<double> latencies_ms, beyond_ms;
  std::int64_t last_synced_us = INT64_MIN;
  PipelineConfig live_config = config;
  if (live_config.sensors.telemetry_hold_us == 0)
    live_config.sensors.telemetry_hold_us =
        std::min(options.telemetry_hold_us, live_config.sensors.max_telemetry_gap_us);
  Pipeline pipeline(live_config, camera, [&](const SliceResult& r) {
    ++s.slices;
    if (r.skip_reason == SkipReason::no_imu || r.skip_reason == SkipReason::no_telemetry) ++s.slices_without_sensors;
    if (trace) trace->write(TraceRow::from(r));
    std::optional<mv::AltitudeEstimate> estimate = autopilot_estimate(r);
    if (!estimate) return;
    // Under the lock: a live stream's clock mapping may still move (the main thread's).
    const std::lock_guard lock(link_mutex);
    const std::int64_t end_us = estimate->ready_us;
    // Late slices go out when they are done; the autopilot maps ODOMETRY's time through
    // TIMESYNC, which carries our clock (never back: an autopilot drops what goes back).
    estimate->ready_us = std::max(end_us, event_now());
    estimate->synced_t_us = last_synced_us = std::max(to_local_ns(r.t_us) / 1000, last_synced_us);
    output.publish(*estimate, send);
    latencies_ms.push_back(static_cast<double>(now_ns() - to_local_ns(end_us)) * 1e-6);
    beyond_ms.push_back(latencies_ms.back() - r.process_ms);
  });

  Pending<ImuSample> imu;
  Pending<TelemetrySample> telemetry;
  // Puts the autopilot's samples on the events' clock and into the pipeline, in order.
  const auto flush_sensors = [&] {
    if (!replaying || !sync.synced()) return;
    const auto place = [&](auto& pending, auto push) {
      auto& v = pending.samples;
      std::size_t kept = 0;
      for (auto& sample : v) {
        // A boot clock in microseconds: anything past 100 years is a broken sample.
        if (sample.t < 0 || sample.t > 3'155'760'000'000'000) {
          ++s.samples_dropped;
          continue;
        }
        sample.t = to_event_us(sample.t * 1000 - sync.offset_ns());
        if (sample.t <= pending.last_pushed) {
          ++s.samples_dropped;
          continue;
        }
        pending.last_pushed = sample.t;
        v[kept++] = sample;
      }
      v.resize(kept);
      if (!v.empty()) push(std::span(v));
      v.clear();
    };
    place(imu, [&](auto span) {
      s.imu_samples += static_cast<std::int64_t>(span.size());
      pipeline.push_imu(span);
    });
    place(telemetry, [&](auto span) {
      s.telemetry_samples += static_cast<std::int64_t>(span.size());
      pipeline.push_telemetry(span);
    });
  };
  const auto on_frame = [&](const mv::Frame& f) {
    ++s.frames_received;
    if (const auto ts = mv::decode<mv::Timesync>(f)) {
      if (const auto answer = sync.on_timesync(*ts, f.header, now_ns())) {
        const std::lock_guard lock(link_mutex);
        send(event_now(), output.encode(*answer));
      }
      return;
    }
    const mv::AutopilotInput::Samples got = input.on_frame(f);
    if (got.imu) imu.samples.push_back(*got.imu);
    if (got.telemetry) telemetry.samples.push_back(*got.telemetry);
    // Before the first events nothing is flushed: keep only the newest (seconds of either).
    const auto cap = [](auto& v) {
      if (v.size() > 16'384) v.erase(v.begin(), v.begin() + 8'192);
    };
    cap(imu.samples);
    cap(telemetry.samples);
  };

  std::int64_t next_sync_ns = now_ns(), next_time_ns = 0;
  const auto periodic = [&] {
    const std::int64_t now = now_ns();
    const std::lock_guard lock(link_mutex);
    if (now >= next_sync_ns) {
      if (!replaying) send(0, output.encode(mv::companion_heartbeat()));
      send(event_now(), output.encode(sync.request(now)));
      next_sync_ns = now + (replaying ? 1'000'000'000 : 100'000'000);
    }
    if (replaying) {
      output.heartbeat_until(event_now(), send);
      if (options.announce_replay_clock && now >= next_time_ns) {
        send(event_now(), output.encode(mv::SystemTime{
                              .time_unix_usec = static_cast<std::uint64_t>(std::max<std::int64_t>(event_now(), 0)),
                              .time_boot_ms = static_cast<std::uint32_t>((now - wall_start_ns) / 1'000'000)}));
        next_time_ns = now + 1'000'000'000;
      }
    }
  };
  std::array<std::uint8_t, 65536> datagram{};
  const auto stopped = [&] { return options.stop != nullptr && options.stop->load(); };
  // Serves the link until `until_ns` on our clock: at most a millisecond per wait, so that
  // the periodic messages keep their rate, and sleeping through the last fraction of one.
  // What has arrived, without waiting: a datagram holds whole frames, so the parser is told
  // its end (a false start in it cannot hold back the frames after it). At most 64 datagrams
  // a pass, so that a flood cannot stop the replay.
  const auto take = [&](std::size_t n) {
    for (int i = 0; n > 0; ++i) {
      parser.push(std::span(datagram).first(n), on_frame);
      parser.finish(on_frame);
      if (i == 63) break;
      n = link.receive(datagram, 0us);
    }
    flush_sensors();
  };
  const auto serve_until = [&](std::int64_t until_ns) {
    for (;;) {
      periodic();
      // Even when behind real time, the link is read: the sensors must keep coming.
      take(link.receive(datagram, 0us));
      const std::int64_t left = until_ns - now_ns();
      if (left <= 0 || stopped()) return;
      if (left >= 1'000'000) {
        take(link.receive(datagram, std::chrono::microseconds(std::min<std::int64_t>(left, 100'000'000) / 1000)));
      } else {
        std::this_thread::sleep_for(std::chrono::nanoseconds(left));
      }
    }
  };

  // The handshake: nothing is replayed until the autopilot's clock is known.
  const std::int64_t give_up_ns = now_ns() + static_cast<std::int64_t>(options.sync_timeout_s * 1e9);
  while (!sync.synced() && !stopped()) {
    if (now_ns() > give_up_ns) {
      char seconds[32];
      std::snprintf(seconds, sizeof seconds, "%g", options.sync_timeout_s);
      throw InputError(link.address(), std::string("no autopilot answered TIMESYNC within ") + seconds + " s");
    }
    serve_until(std::min(give_up_ns, now_ns() + 50'000'000));
  }

  EventBuffer batch;
  const std::int64_t started_ns = now_ns();
  std::int64_t last_t = 0;
  // Events that arrive in real time go on as they come. Their clock is put on ours by the
  // first packet: its last event happened when it arrived, less the network's delay (which the
  // latencies then leave out).
  while (live_source != nullptr && !stopped()) {
    periodic();
    take(link.receive(datagram, 0us));
    if (!live_source->read_for(batch, 1ms)) break;
    if (batch.empty()) continue;
    const std::int64_t now = now_ns();
    const double ahead_ns =
        (static_cast<double>(batch.back().t) - static_cast<double>(replaying ? t0_us : batch.front().t)) * 1e3;
    if (!(ahead_ns < 1e17)) {  // three years: a broken timestamp, which would overflow our clock
      throw InputError(live_source->name(),
                       "event time " + std::to_string(batch.back().t) + " us is years from the stream's start");
    }
    // The first packet fixes the mapping: a later change would move the times already given
    // to the pipeline and the autopilot.
    if (!replaying) {
      const std::lock_guard lock(link_mutex);
      t0_us = batch.front().t;
      replaying = true;
      next_time_ns = now;
      wall_start_ns = now - static_cast<std::int64_t>(ahead_ns);
    }
    flush_sensors();
    pipeline.push_events(batch);
    s.events += static_cast<std::int64_t>(batch.size());
    last_t = batch.back().t;
  }
  while (live_source == nullptr && !stopped() && events.read(batch)) {
    if (batch.empty()) continue;
    if (!replaying) {
      t0_us = batch.front().t;
      wall_start_ns = now_ns();
      replaying = true;
      next_time_ns = wall_start_ns;
    }
    // In pieces of at most 0.25 ms of the events' time, each handed over when it is due.
    for (std::size_t i = 0; i < batch.size() && !stopped();) {
      std::size_t j = i + 1;
      while (j < batch.size() && batch[j].t - batch[i].t < 250) ++j;
      serve_until(to_local_ns(batch[j - 1].t));
      flush_sensors();
      pipeline.push_events(EventView(batch).subspan(i, j - i));
      s.events += static_cast<std::int64_t>(j - i);
      last_t = batch[j - 1].t;
      i = j;
    }
  }
  s.stopped = stopped();
  // The sensors covering the last slices are still on their way.
  if (replaying && !s.stopped) serve_until(to_local_ns(last_t) + 300'000'000);
  flush_sensors();
  pipeline.finish();
  s.wall_s = static_cast<double>(now_ns() - started_ns) * 1e-9;
  s.send_failures = static_cast<std::int64_t>(link.send_failures());
  s.bad_checksums = static_cast<std::int64_t>(parser.stats().bad_checksums);
  s.estimates = output.estimates();
  s.tilted = output.tilted();
  s.implausible_samples = input.implausible();
  s.first_implausible = input.first_implausible();
  s.ignored_datagrams = static_cast<std::int64_t>(link.ignored_datagrams());
  s.ignored_frames = static_cast<std::int64_t>(link.ignored_frames());
  s.latency_p50_ms = percentile(latencies_ms, 0.5);
  s.latency_p99_ms = percentile(latencies_ms, 0.99);
  s.beyond_processing_p50_ms = percentile(beyond_ms, 0.5);
  s.beyond_processing_p99_ms = percentile(beyond_ms, 0.99);
  s.latency_max_ms = latencies_ms.empty() ? 0 : *std::max_element(latencies_ms.begin(), latencies_ms.end());
  s.estimates_per_s = s.wall_s > 0 ? static_cast<double>(s.estimates) / s.wall_s : 0;
  s.clock_offset_ns = sync.offset_ns();
  s.clock_round_trip_ns = sync.round_trip_ns();
  if (trace) trace->close();
  if (tlog) tlog->commit();
  return s;
}

}  // namespace

LiveRunSummary run_live(const CameraModel& camera, EventSource& events, mv::UdpLink& link, const PipelineConfig& config,
                        const LiveRunOptions& options) {
  return run(camera, events, nullptr, link, config, options);
}

LiveRunSummary run_live(const CameraModel& camera, RealTimeEventSource& events, mv::UdpLink& link,
                        const PipelineConfig& config, const LiveRunOptions& options) {
  return run(camera, events, &events, link, config, options);
}

FlightFiles live_flight_files(const std::filesystem::path& folder, const FlightFiles& given) {
  FlightFiles files;
  if (!folder.empty()) files = find_flight_files(folder);
  if (!given.events.empty()) files.events = given.events;
  if (!given.camera.empty()) files.camera = given.camera;
  if (!given.config.empty()) files.config = given.config;
  if (files.events.empty() || files.camera.empty())
    throw ConfigError("live needs the events and the camera: --flight DIR, or --events and --camera");
  return files;
}

LiveInputs open_live_inputs(const FlightFiles& files, int threads, double speed) {
  LiveInputs in{.camera = read_camera_yaml(files.camera), .config = read_run_config(files.config, threads)};
  const bool from_network = Aedat4NetworkSource::is_address(files.events.string());
  if (from_network && speed != 1)
    throw ConfigError("--speed is for a replayed file: a network stream plays at its own pace");
  if (from_network) {
    in.stream = std::make_unique<Aedat4NetworkSource>(files.events.string(),
                                                      Aedat4NetworkSourceConfig{.resolution = in.camera.resolution});
  } else {
    in.file = std::make_unique<EventFileReader>(files.events);
  }
  return in;
}

LiveRunSummary run_live(LiveInputs& in, mv::UdpLink& link, const LiveRunOptions& options) {
  return in.stream ? run_live(in.camera, *in.stream, link, in.config, options)
                   : run_live(in.camera, *in.file, link, in.config, options);
}

std::string live_summary_text(const LiveRunSummary& s, const std::string& autopilot) {
  char buf[512];  // numbers only: the address, of any length, is appended
  std::snprintf(buf, sizeof buf, "live       %lld events, %lld slices, %lld estimates: ", static_cast<long long>(s.events),
                static_cast<long long>(s.slices), static_cast<long long>(s.estimates));
  std::string text = buf + mavlink::sent_messages_text(s.sent) + " sent to " + autopilot;
  std::snprintf(buf, sizeof buf, " (%.1f per s) over %.2f s%s\n", s.estimates_per_s, s.wall_s,
                s.stopped ? ", stopped by a signal" : "");
  text += buf;
  std::snprintf(buf, sizeof buf,
                "latency    p50 %.2f ms, p99 %.2f ms, max %.2f ms from a slice's end to its estimate on the "
                "wire; less the slice's processing p50 %.2f ms, p99 %.2f ms\n",
                s.latency_p50_ms, s.latency_p99_ms, s.latency_max_ms, s.beyond_processing_p50_ms,
                s.beyond_processing_p99_ms);
  text += buf;
  std::snprintf(buf, sizeof buf,
                "autopilot  %lld frames in (%lld bad checksums), %lld IMU and %lld telemetry samples (%lld "
                "dropped), clock offset %.3f ms (round trip %.0f us); %lld frames out (%lld failed)\n",
                static_cast<long long>(s.frames_received), static_cast<long long>(s.bad_checksums),
                static_cast<long long>(s.imu_samples), static_cast<long long>(s.telemetry_samples),
                static_cast<long long>(s.samples_dropped), static_cast<double>(s.clock_offset_ns) * 1e-6,
                static_cast<double>(s.clock_round_trip_ns) * 1e-3, static_cast<long long>(s.frames_sent),
                static_cast<long long>(s.send_failures));
  text += buf;
  if (s.implausible_samples > 0 || s.ignored_datagrams > 0) {
    std::snprintf(buf, sizeof buf,
                  "ignored    %lld samples beyond the physical limits; %lld datagrams from other addresses "
                  "(%lld good MAVLink frames)\n",
                  static_cast<long long>(s.implausible_samples), static_cast<long long>(s.ignored_datagrams),
                  static_cast<long long>(s.ignored_frames));
    text += buf;
  }
  return text;
}

std::vector<std::string> live_warnings(const LiveRunSummary& s) {
  std::vector<std::string> out;
  if (s.slices_without_sensors > std::max<std::int64_t>(2, s.slices / 50)) {
    out.push_back(std::to_string(s.slices_without_sensors) + " of " + std::to_string(s.slices) +
                  " slices had no IMU or telemetry from the autopilot (does it stream HIGHRES_IMU, ATTITUDE and "
                  "VFR_HUD?)");
  }
  if (s.implausible_samples > 0) {
    out.push_back(std::to_string(s.implausible_samples) +
                  " IMU or telemetry samples from the autopilot were dropped as beyond the physical limits (the "
                  "first: " + s.first_implausible + ")");
  }
  if (const std::string w = mavlink::tilt_warning(s.tilted, s.estimates); !w.empty()) out.push_back(w);
  if (s.ignored_frames > 0) {
    out.push_back(std::to_string(s.ignored_frames) +
                  " good MAVLink frames came from addresses other than the autopilot's and were ignored");
  }
  return out;
}

}  // namespace evalt
