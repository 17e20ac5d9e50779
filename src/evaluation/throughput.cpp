#include "evalt/evaluation/throughput.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>

#include "evalt/core/error.hpp"
#include "evalt/core/stopwatch.hpp"
#include "evalt/pipeline/pipeline.hpp"

namespace evalt {
namespace {

/// OpenCV's own thread count for the duration of a measurement.
class OpenCvThreads {
public:
  explicit OpenCvThreads(int n) : saved_(cv::getNumThreads()) { cv::setNumThreads(n); }
  ~OpenCvThreads() { cv::setNumThreads(saved_); }

private:
  int saved_;
};

}  // namespace

void Densifier::append(EventView events, EventBuffer& out) {
  static constexpr int jitter[9][2] = {{0, 0}, {1, 0}, {0, 1}, {-1, 0}, {0, -1}, {1, 1}, {-1, -1}, {1, -1}, {-1, 1}};
  const int w = resolution.width, h = resolution.height;
  for (const Event& original : events) {
    carry += copies;
    const auto n = static_cast<int>(carry);
    carry -= n;
    for (int c = 0; c < n; ++c) {
      Event e = original;
      const auto& d = jitter[turn++ % 9];
      e.x = static_cast<std::uint16_t>(std::clamp(e.x + d[0], 0, w - 1));
      e.y = static_cast<std::uint16_t>(std::clamp(e.y + d[1], 0, h - 1));
      out.push_back(e);
    }
  }
}

DensifiedEventSource::DensifiedEventSource(EventSource& source, double copies, cv::Size resolution)
    : source_(source), densify_{.copies = copies, .resolution = resolution} {
  if (!(copies > 0 && copies <= 1000)) throw ConfigError("densify: the factor must be in (0, 1000]");
}

bool DensifiedEventSource::read(EventBuffer& batch) {
  while (source_.read(original_)) {
    batch.clear();
    densify_.append(original_, batch);
    if (!batch.empty()) return true;
  }
  batch.clear();
  return false;
}

ThroughputCase measure_throughput(const ReplayFlight& flight, const PipelineConfig& base, double meps,
                                  std::int64_t window_us, int threads, int slices, const ThroughputConfig& how) {
  if (flight.events.size() < 2) throw ConfigError("bench: the replay flight has no events");
  if (!(meps > 0) || window_us < 1000 || threads < 1 || slices < 1) throw ConfigError("bench: bad case");
  if (how.warmup_slices < 0 || how.packet_us < 1 || how.min_slices < 1 || !(how.max_replay_bytes > 0) ||
      !(how.core_speed >= 0.05 && how.core_speed <= 1)) {
    throw ConfigError("bench: bad throughput config");
  }
  const double native = static_cast<double>(flight.events.size()) /
                        (static_cast<double>(flight.events.back().t - flight.events.front().t) * 1e-6) * 1e-6;
  const double copies = meps / native;

  PipelineConfig config = base;
  config.adaptive_slicing = false;
  config.slicer.window_us = window_us;
  set_threads(config, threads);
  config.shed_control.target_load *= how.core_speed;
  const OpenCvThreads opencv(opencv_threads_for(threads));

  // The whole replay is made before the clock starts: making it while timing would charge the
  // bench's own work to the pipeline, and making it between windows would hand the worker
  // thread free time. Past the memory cap, fewer slices are timed.
  const int warmup = how.warmup_slices;
  const double window_events = meps * static_cast<double>(window_us);
  const int fit = static_cast<int>(how.max_replay_bytes / (window_events * sizeof(Event))) - warmup - 1;
  slices = std::max(std::min(slices, fit), std::min(slices, how.min_slices));
  const int windows = slices + warmup + 1;

  // Window by window: the events of [t, t + window), each repeated about `copies` times (timing
  // one pixel's chain of dependent writes would understate the accumulator by half).
  Densifier densify{.copies = copies, .resolution = flight.camera.resolution};
  EventBuffer& replay = flight.scratch;
  replay.clear();
  replay.reserve(static_cast<std::size_t>(window_events * windows * 1.1) + 16);
  std::vector<std::size_t> window_begin;
  std::size_t next = 0;
  std::int64_t t = flight.events.front().t;
  for (int k = 0; k < windows && next < flight.events.size(); ++k) {
    window_begin.push_back(replay.size());
    const std::int64_t end = t + window_us;
    const std::size_t from = next;
    while (next < flight.events.size() && flight.events[next].t < end) ++next;
    densify.append(EventView(flight.events).subspan(from, next - from), replay);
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

  // Each window arrives in packets, as a camera driver delivers them. Window k's wall
  // time covers its packets' pushes: accumulating it, plus finishing slice k - 1 (sequential)
  // or waiting for the worker (threaded). Real time means every window is done within itself.
  for (std::size_t k = 0; k + 1 < window_begin.size(); ++k) {
    const EventView events = EventView(replay).subspan(window_begin[k], window_begin[k + 1] - window_begin[k]);
    const Stopwatch watch;
    for (std::size_t i = 0; i < events.size();) {
      const std::int64_t packet_end = events[i].t + how.packet_us;
      const auto j = static_cast<std::size_t>(std::lower_bound(events.begin() + static_cast<std::ptrdiff_t>(i),
                                                               events.end(), packet_end,
                                                               [](const Event& e, std::int64_t v) { return e.t < v; }) -
                                              events.begin());
      pipeline.push_events(events.subspan(i, j - i));
      i = j;
    }
    const double ms = watch.ms() / how.core_speed;
    if (k > static_cast<std::size_t>(warmup)) times.push_back(ms);
  }
  pipeline.finish();
  if (times.empty() || results.size() < times.size())
    throw ConfigError("bench: the replay flight is too short for this window");
  // Stage means over the slices that the timed windows completed.
  const std::size_t first = static_cast<std::size_t>(warmup);
  std::size_t counted = 0;
  for (std::size_t i = first; i < results.size() && counted < times.size(); ++i, ++counted) {
    const SliceResult& r = results[i];
    out.accumulate_ms += r.accumulate_ms;
    out.events += static_cast<double>(r.events);
    out.events_used += static_cast<double>(r.events_used);
    out.corner_budget += r.corner_budget;
    out.binned += r.binning == 2 ? 1 : 0;
    out.detect_ms += r.detect_ms;
    out.pyramid_ms += r.pyramid_ms;
    out.track_ms += r.track_ms;
    out.derotate_ms += r.derotate_ms;
    out.estimate_ms += r.estimate_ms;
  }
  // Counts are means over the slices; times are also as the slower core would take them.
  const double stages = static_cast<double>(std::max<std::size_t>(counted, 1));
  const double stage_ms = stages * how.core_speed;
  out.events /= stages;
  out.events_used /= stages;
  out.corner_budget /= stages;
  out.binned /= stages;
  out.accumulate_ms /= stage_ms;
  out.detect_ms /= stage_ms;
  out.pyramid_ms /= stage_ms;
  out.track_ms /= stage_ms;
  out.derotate_ms /= stage_ms;
  out.estimate_ms /= stage_ms;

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
                         double low, double high, int slices, const ThroughputConfig& how) {
  if (how.attempts < 1 || !(how.tolerance > 0)) throw ConfigError("bench: bad throughput config");
  // With two tries, VM noise still sent about one bisection in three far below the limit on
  // the 2-core VM; three is the default.
  const auto realtime = [&](double meps) {
    for (int attempt = 0; attempt < how.attempts; ++attempt) {
      if (measure_throughput(flight, base, meps, window_us, threads, slices, how).realtime()) return true;
    }
    return false;
  };
  if (!realtime(low)) return 0;
  if (realtime(high)) return high;
  while (high / low > 1 + how.tolerance) {
    const double mid = std::sqrt(low * high);
    (realtime(mid) ? low : high) = mid;
  }
  return low;
}

ReplayFlight make_replay(const CameraModel& camera, EventSource& events, const FlightLogs& logs,
                         std::int64_t max_span_us) {
  ReplayFlight f;
  f.camera = camera;
  EventBuffer batch;
  while (events.read(batch)) {
    f.events.insert(f.events.end(), batch.begin(), batch.end());
    if (!f.events.empty() && f.events.back().t - f.events.front().t > max_span_us) break;
  }
  f.imu = logs.imu;
  f.telemetry = logs.telemetry;
  return f;
}

ThroughputResults run_throughput_plan(const ReplayFlight& flight, const ThroughputPlan& plan,
                                      const std::function<void(const ThroughputCase&)>& on_case,
                                      const std::function<void(const RealtimeLimit&)>& on_limit) {
  const PipelineConfig& base = plan.pipeline;
  const ThroughputConfig how{.core_speed = plan.core_speed};
  ThroughputResults out;
  for (const double w : plan.windows_ms) {
    const auto window_us = static_cast<std::int64_t>(w * 1000);
    for (const int n : plan.threads) {
      for (const double r : plan.rates_meps) {
        out.cases.push_back(measure_throughput(flight, base, r, window_us, n, plan.slices, how));
        if (on_case) on_case(out.cases.back());
      }
      out.limits.push_back(
          {w, n, max_realtime_meps(flight, base, window_us, n, 1, plan.max_rate_meps, plan.slices, how)});
      if (on_limit) on_limit(out.limits.back());
    }
  }
  return out;
}

std::string throughput_json(const ThroughputResults& results) {
  using Json = nlohmann::ordered_json;
  Json cases = Json::array(), limits = Json::array();
  for (const ThroughputCase& c : results.cases) {
    cases.push_back({{"window_ms", static_cast<double>(c.window_us) * 1e-3},
                     {"threads", c.threads},
                     {"meps", c.meps},
                     {"mean_ms", c.mean_ms},
                     {"p99_ms", c.p99_ms},
                     {"slack_ms", c.slack_ms},
                     {"realtime_fraction", c.realtime_fraction},
                     {"accumulate_ms", c.accumulate_ms},
                     {"detect_ms", c.detect_ms},
                     {"pyramid_ms", c.pyramid_ms},
                     {"track_ms", c.track_ms},
                     {"derotate_ms", c.derotate_ms},
                     {"estimate_ms", c.estimate_ms},
                     {"events", c.events},
                     {"events_used", c.events_used},
                     {"corner_budget", c.corner_budget},
                     {"binned_fraction", c.binned}});
  }
  for (const RealtimeLimit& l : results.limits) {
    limits.push_back({{"window_ms", l.window_ms}, {"threads", l.threads}, {"max_realtime_meps", l.max_realtime_meps}});
  }
  Json j;
  j["cases"] = std::move(cases);
  j["max_realtime"] = std::move(limits);
  return j.dump(2) + "\n";
}

}  // namespace evalt
