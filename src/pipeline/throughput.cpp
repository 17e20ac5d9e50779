#include "evalt/pipeline/throughput.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/core/utility.hpp>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

using Clock = std::chrono::steady_clock;

/// OpenCV's own thread count for the duration of a measurement.
class OpenCvThreads {
public:
  explicit OpenCvThreads(int n) : saved_(cv::getNumThreads()) { cv::setNumThreads(n); }
  ~OpenCvThreads() { cv::setNumThreads(saved_); }

private:
  int saved_;
};

}  // namespace

ThroughputCase measure_throughput(const ReplayFlight& flight, const PipelineConfig& base, double meps,
                                  std::int64_t window_us, int threads, int slices) {
  if (flight.events.size() < 2) throw ConfigError("bench: the replay flight has no events");
  if (!(meps > 0) || window_us < 1000 || threads < 1 || slices < 1) throw ConfigError("bench: bad case");
  const double native = static_cast<double>(flight.events.size()) /
                        (static_cast<double>(flight.events.back().t - flight.events.front().t) * 1e-6) * 1e-6;
  const double copies = meps / native;

  PipelineConfig config = base;
  config.adaptive_slicing = false;
  config.slicer.window_us = window_us;
  set_threads(config, threads);
  const OpenCvThreads opencv(opencv_threads_for(threads));

  // The whole replay is made before the clock starts: making it while timing would charge the
  // bench's own work to the pipeline, and making it between windows would hand the worker
  // thread free time. Past the memory cap, fewer slices are timed.
  const int warmup = 2;
  const double window_events = meps * static_cast<double>(window_us);
  constexpr double max_replay_bytes = 1.5 * 1024 * 1024 * 1024;
  const int fit = static_cast<int>(max_replay_bytes / (window_events * sizeof(Event))) - warmup - 1;
  slices = std::max(std::min(slices, fit), std::min(slices, 5));
  const int windows = slices + warmup + 1;

  // Window by window: the events of [t, t + window), each repeated about `copies` times.
  // Copies go to the 3x3 neighbourhood of the original pixel in turn: consecutive writes to one
  // pixel would make accumulation a chain of dependent read-modify-writes that no real stream
  // has, and timing that would understate the accumulator by half.
  static constexpr int jitter[9][2] = {{0, 0}, {1, 0}, {0, 1}, {-1, 0}, {0, -1}, {1, 1}, {-1, -1}, {1, -1}, {-1, 1}};
  const int w = flight.camera.resolution.width, h = flight.camera.resolution.height;
  EventBuffer& replay = flight.scratch;
  replay.clear();
  replay.reserve(static_cast<std::size_t>(window_events * windows * 1.1) + 16);
  std::vector<std::size_t> window_begin;
  unsigned turn = 0;
  std::size_t next = 0;
  double carry = 0;
  std::int64_t t = flight.events.front().t;
  for (int k = 0; k < windows && next < flight.events.size(); ++k) {
    window_begin.push_back(replay.size());
    const std::int64_t end = t + window_us;
    for (; next < flight.events.size() && flight.events[next].t < end; ++next) {
      carry += copies;
      const auto n = static_cast<int>(carry);
      carry -= n;
      for (int c = 0; c < n; ++c) {
        Event e = flight.events[next];
        const auto& d = jitter[turn++ % 9];
        e.x = static_cast<std::uint16_t>(std::clamp(e.x + d[0], 0, w - 1));
        e.y = static_cast<std::uint16_t>(std::clamp(e.y + d[1], 0, h - 1));
        replay.push_back(e);
      }
    }
    t = end;
  }
  window_begin.push_back(replay.size());

  ThroughputCase out;
  out.meps = meps;
  out.window_us = window_us;
  out.threads = threads;
  std::vector<double> times;
  std::vector<SliceResult> results;
  results.reserve(static_cast<std::size_t>(windows) + 2);
  Pipeline pipeline(config, flight.camera, [&](const SliceResult& r) { results.push_back(r); });
  pipeline.push_imu(flight.imu);
  pipeline.push_telemetry(flight.telemetry);

  // Each window arrives in 1 ms packets, as a camera driver delivers them. Window k's wall
  // time covers its packets' pushes: accumulating it, plus finishing slice k - 1 (sequential)
  // or waiting for the worker (threaded). Real time means every window is done within itself.
  for (std::size_t k = 0; k + 1 < window_begin.size(); ++k) {
    const EventView events = EventView(replay).subspan(window_begin[k], window_begin[k + 1] - window_begin[k]);
    const auto start = Clock::now();
    for (std::size_t i = 0; i < events.size();) {
      const std::int64_t packet_end = events[i].t + 1000;
      const auto j = static_cast<std::size_t>(
          std::lower_bound(events.begin() + static_cast<std::ptrdiff_t>(i), events.end(), packet_end,
                           [](const Event& e, std::int64_t v) { return e.t < v; }) -
          events.begin());
      pipeline.push_events(events.subspan(i, j - i));
      i = j;
    }
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    if (k > static_cast<std::size_t>(warmup)) times.push_back(ms);
  }
  pipeline.finish();
  if (times.empty() || results.size() < times.size()) throw ConfigError("bench: the replay flight is too short for this window");
  // Stage means over the slices that the timed windows completed.
  const std::size_t first = static_cast<std::size_t>(warmup);
  std::size_t counted = 0;
  for (std::size_t i = first; i < results.size() && counted < times.size(); ++i, ++counted) {
    const SliceResult& r = results[i];
    out.accumulate_ms += r.accumulate_ms;
    out.detect_ms += r.detect_ms;
    out.pyramid_ms += r.pyramid_ms;
    out.track_ms += r.track_ms;
    out.derotate_ms += r.derotate_ms;
    out.estimate_ms += r.estimate_ms;
  }
  const double stages = static_cast<double>(std::max<std::size_t>(counted, 1));
  out.accumulate_ms /= stages;
  out.detect_ms /= stages;
  out.pyramid_ms /= stages;
  out.track_ms /= stages;
  out.derotate_ms /= stages;
  out.estimate_ms /= stages;

  const double n = static_cast<double>(times.size());
  out.slices = static_cast<int>(times.size());
  double sum = 0;
  int within = 0;
  for (const double ms : times) {
    sum += ms;
    within += ms <= static_cast<double>(window_us) * 1e-3 ? 1 : 0;
  }
  out.mean_ms = sum / n;
  std::sort(times.begin(), times.end());
  out.max_ms = times.back();
  out.p99_ms = times[std::min(times.size() - 1, static_cast<std::size_t>(std::ceil(0.99 * n)) - 1)];
  out.slack_ms = static_cast<double>(window_us) * 1e-3 - out.mean_ms;
  out.realtime_fraction = within / n;
  return out;
}

double max_realtime_meps(const ReplayFlight& flight, const PipelineConfig& base, std::int64_t window_us, int threads,
                         double low, double high, int slices) {
  // A rate fails only when three measurements fail: one preempted slice on a shared machine is
  // noise, not the pipeline's limit, and with two tries such noise still sent about one
  // bisection in three far below the limit on the 2-core VM.
  const auto realtime = [&](double meps) {
    for (int attempt = 0; attempt < 3; ++attempt) {
      if (measure_throughput(flight, base, meps, window_us, threads, slices).realtime()) return true;
    }
    return false;
  };
  if (!realtime(low)) return 0;
  if (realtime(high)) return high;
  while (high / low > 1.03) {
    const double mid = std::sqrt(low * high);
    (realtime(mid) ? low : high) = mid;
  }
  return low;
}

}  // namespace evalt
