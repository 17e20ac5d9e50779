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
  config.flow.pipelined = threads >= 2;
  const OpenCvThreads opencv(threads);

  ThroughputCase out;
  out.meps = meps;
  out.window_us = window_us;
  out.threads = threads;
  std::vector<double> times;
  std::vector<SliceResult> results;
  Pipeline pipeline(config, flight.camera, [&](const SliceResult& r) { results.push_back(r); });
  pipeline.push_imu(flight.imu);
  pipeline.push_telemetry(flight.telemetry);

  // Replay window by window: the events of [t, t + window), each repeated about `copies` times.
  // Copies go to the 3x3 neighbourhood of the original pixel in turn: consecutive writes to one
  // pixel would make accumulation a chain of dependent read-modify-writes that no real stream
  // has, and timing that would understate the accumulator by half.
  static constexpr int jitter[9][2] = {{0, 0}, {1, 0}, {0, 1}, {-1, 0}, {0, -1}, {1, 1}, {-1, -1}, {1, -1}, {-1, 1}};
  const int w = flight.camera.resolution.width, h = flight.camera.resolution.height;
  unsigned turn = 0;
  const int warmup = 2;
  EventBuffer batch;
  batch.reserve(static_cast<std::size_t>(meps * 1e6 * static_cast<double>(window_us) * 1e-6 * 1.2) + 16);
  std::size_t next = 0;
  double carry = 0;
  std::int64_t t = flight.events.front().t;
  for (int s = 0; s < slices + warmup + 1 && next < flight.events.size(); ++s) {
    batch.clear();
    const std::int64_t end = t + window_us;
    while (next < flight.events.size() && flight.events[next].t < end) {
      carry += copies;
      const auto n = static_cast<int>(carry);
      carry -= n;
      for (int k = 0; k < n; ++k) {
        Event e = flight.events[next];
        const auto& d = jitter[turn++ % 9];
        e.x = static_cast<std::uint16_t>(std::clamp(e.x + d[0], 0, w - 1));
        e.y = static_cast<std::uint16_t>(std::clamp(e.y + d[1], 0, h - 1));
        batch.push_back(e);
      }
      ++next;
    }
    t = end;
    const std::size_t before = results.size();
    const auto start = Clock::now();
    pipeline.push_events(batch);  // completes the previous slice and processes it
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    if (results.size() > before && s > warmup) {
      times.push_back(ms);
      const SliceResult& r = results.back();
      out.accumulate_ms += r.accumulate_ms;
      out.detect_ms += r.detect_ms;
      out.pyramid_ms += r.pyramid_ms;
      out.track_ms += r.track_ms;
      out.derotate_ms += r.derotate_ms;
      out.estimate_ms += r.estimate_ms;
    }
  }
  if (times.empty()) throw ConfigError("bench: the replay flight is too short for this window");
  const double n = static_cast<double>(times.size());
  out.slices = static_cast<int>(times.size());
  out.accumulate_ms /= n;
  out.detect_ms /= n;
  out.pyramid_ms /= n;
  out.track_ms /= n;
  out.derotate_ms /= n;
  out.estimate_ms /= n;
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
  // A rate fails only when it fails twice: one preempted slice on a shared machine is noise,
  // not the pipeline's limit.
  const auto realtime = [&](double meps) {
    return measure_throughput(flight, base, meps, window_us, threads, slices).realtime() ||
           measure_throughput(flight, base, meps, window_us, threads, slices).realtime();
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
