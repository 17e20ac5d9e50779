#include "evalt/pipeline/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <string>
#include <utility>

#include <opencv2/core.hpp>

#include "core/worker_thread.hpp"
#include "evalt/core/error.hpp"

namespace evalt {
namespace {

using Clock = std::chrono::steady_clock;
double ms_between(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

/// Telemetry linearly interpolated at t; nothing outside the samples or across a gap over 1 s.
std::optional<TelemetrySample> telemetry_at(const std::vector<TelemetrySample>& s, std::int64_t t) {
  if (s.empty() || t < s.front().t || t > s.back().t) return std::nullopt;
  const auto it = std::lower_bound(s.begin(), s.end(), t, [](const TelemetrySample& x, std::int64_t v) { return x.t < v; });
  if (it->t == t) return *it;
  const TelemetrySample& b = *it;
  const TelemetrySample& a = *std::prev(it);
  if (b.t - a.t > 1'000'000) return std::nullopt;
  const double f = static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t);
  TelemetrySample out;
  out.t = t;
  out.airspeed = a.airspeed + f * (b.airspeed - a.airspeed);
  out.roll = a.roll + f * (b.roll - a.roll);
  out.pitch = a.pitch + f * (b.pitch - a.pitch);
  if (a.groundspeed && b.groundspeed) out.groundspeed = *a.groundspeed + f * (*b.groundspeed - *a.groundspeed);
  return out;
}

}  // namespace

/// What the front half (slicing, accumulation, sensor lookup: the caller's thread) hands the
/// back half (flow, derotation, estimation: the caller's thread, or the worker when
/// `accumulate_beside_flow`).
struct SliceJob {
  SliceEnd slice;
  double accumulate_ms = 0;
  std::optional<CameraRotation> rotation;  // camera rotation from the previous slice's mid-time
  std::optional<TelemetrySample> telemetry;  // at this slice's mid-time
};

struct Pipeline::State {
  PipelineConfig config;
  CameraModel camera;
  Callback callback;

  // Front half: only the caller's thread touches these.
  Slicer slicer;
  EdgeAccumulator accumulator;
  GyroIntegrator gyro;
  std::vector<ImuSample> imu;
  std::vector<TelemetrySample> telemetry;
  EventBuffer pending;  // events waiting for the sensors
  std::int64_t latest_event_t = std::numeric_limits<std::int64_t>::min();
  std::int64_t oldest_needed_t = std::numeric_limits<std::int64_t>::min();
  std::optional<std::int64_t> previous_mid;
  cv::Mat accumulating;  // the edge image of the slice in progress
  bool image_started = false;
  cv::Mat helper_image;  // the worker's share of it, when it helps
  bool helper_started = false;
  double accumulate_ms = 0;

  // Back half: the worker's while it runs; the caller's between `wait` and `start`.
  PIAdaptiveSlicer adaptive;
  SparseFlow flow;
  std::unique_ptr<Derotator> derotator;
  AltitudeEstimator estimator;
  AltitudeFilter filter;
  bool processed_any = false;
  SliceJob job;
  cv::Mat edges;  // the job's edge image
  FlowField flow_field;
  std::vector<std::uint32_t> kept;
  DerotatedFlow derotated;
  std::optional<std::int64_t> next_window_us;  // the adaptive slicer's decision on the job

  std::unique_ptr<detail::WorkerThread> worker;  // last: stopped before the rest goes

  static PipelineConfig prepared(PipelineConfig c, const CameraModel& camera) {
    camera.validate();
    c.accumulator.resolution = camera.resolution;
    c.altitude.tilt_deg = camera.tilt_deg;
    c.slicer.mode = SliceMode::time_window;
    if (c.adaptive_slicing) c.slicer.window_us = c.adaptive.initial_window_us;
    return c;
  }

  State(PipelineConfig c, const CameraModel& cam, Callback cb)
      : config(prepared(std::move(c), cam)),
        camera(cam),
        callback(std::move(cb)),
        slicer(config.slicer),
        accumulator(config.accumulator),
        gyro({cam.R_cam_imu, config.gyro_bias}),
        adaptive(config.adaptive),
        flow(config.flow),
        derotator(make_derotator(config.derotation, cam)),
        estimator(config.altitude),
        filter(config.filter) {
    if (config.max_sensor_lag_us < 0) throw ConfigError("Pipeline: max_sensor_lag_us must be >= 0");
    if (config.accumulate_beside_flow) worker = std::make_unique<detail::WorkerThread>([this] { process(); });
  }

  /// The time up to which both sensors have data.
  std::int64_t sensors_ready_until() const {
    if (imu.empty() || telemetry.empty()) return std::numeric_limits<std::int64_t>::min();
    return std::min(imu.back().t, telemetry.back().t);
  }

  // ---- front half ----

  void add_events(EventView part) {
    const auto t = Clock::now();
    if (!image_started) {
      accumulator.reset(accumulating);
      image_started = true;
    }
    // An idle worker takes half of a large part into its own image, merged at the slice's end:
    // count images add up (saturation included), so the result does not depend on the split.
    if (worker && config.accumulator.encoding == EdgeEncoding::count && config.split_accumulation_from > 0 &&
        part.size() >= config.split_accumulation_from && worker->idle()) {
      if (!helper_started) {
        accumulator.reset(helper_image);
        helper_started = true;
      }
      const std::size_t half = part.size() / 2;
      const EventView second = part.subspan(half);
      const auto help = [&] { accumulator.add(second, helper_image); };
      worker->start(help);
      try {
        accumulator.add(part.first(half), accumulating);
      } catch (...) {
        worker->settle();  // `help` refers to this frame; this thread's error is the one to report
        throw;
      }
      worker->wait();
    } else {
      accumulator.add(part, accumulating);
    }
    accumulate_ms += ms_between(t, Clock::now());
  }

  void end_slice(const SliceEnd& slice) {
    if (!image_started) accumulator.reset(accumulating);  // an empty slice: a blank image
    if (helper_started) {
      const auto t = Clock::now();
      cv::add(accumulating, helper_image, accumulating);  // saturating, as accumulation is
      helper_started = false;
      accumulate_ms += ms_between(t, Clock::now());
    }
    SliceJob next;
    next.slice = slice;
    next.accumulate_ms = accumulate_ms;
    const std::int64_t mid = slice.mid_time();
    if (previous_mid) next.rotation = gyro.rotation(imu, *previous_mid, mid);
    next.telemetry = telemetry_at(telemetry, mid);
    oldest_needed_t = previous_mid.value_or(mid);
    previous_mid = mid;
    image_started = false;
    accumulate_ms = 0;

    // The back half must be done with the previous slice before its inputs are replaced.
    if (worker) worker->wait();
    apply_window_decision();  // with the worker: slice i - 1's decision, for slice i + 1
    job = next;
    std::swap(edges, accumulating);  // no copy, and no allocation once both have been used
    if (worker) {
      worker->start();
      return;
    }
    process();
    apply_window_decision();  // sequential: this slice's decision, for slice i + 1
  }

  /// Called from inside the slicer's end-of-slice callback, a window length applies to the
  /// next slice to begin.
  void apply_window_decision() {
    if (next_window_us) slicer.set_window_us(*std::exchange(next_window_us, std::nullopt));
  }

  void feed(EventView events) {
    slicer.push_parts(
        events, [this](EventView part) { add_events(part); }, [this](const SliceEnd& s) { end_slice(s); });
  }

  void release() {
    if (pending.empty()) return;
    const std::int64_t ready = std::max(sensors_ready_until(), latest_event_t - config.max_sensor_lag_us);
    const auto cut = std::upper_bound(pending.begin(), pending.end(), ready, [](std::int64_t t, const Event& e) { return t < e.t; });
    if (cut == pending.begin()) return;
    const auto n = static_cast<std::size_t>(cut - pending.begin());
    feed(EventView(pending).subspan(0, n));
    pending.erase(pending.begin(), cut);
  }

  void push_events(EventView events) {
    if (events.empty()) return;
    latest_event_t = std::max(latest_event_t, events.back().t);
    if (pending.empty() && sensors_ready_until() >= events.back().t) {
      feed(events);  // the offline case: no copy
      return;
    }
    pending.insert(pending.end(), events.begin(), events.end());
    release();
  }

  template <class Sample>
  void append(std::vector<Sample>& to, std::span<const Sample> samples, const char* what) {
    for (const Sample& s : samples) {
      if (!to.empty() && s.t < to.back().t) {
        throw InputError(what, "timestamp " + std::to_string(s.t) + " us is earlier than the previous " +
                                   std::to_string(to.back().t) + " us");
      }
      to.push_back(s);
    }
    // Forget what no slice can need any more (kept: one second before the oldest interval).
    if (oldest_needed_t == std::numeric_limits<std::int64_t>::min()) {
      release();
      return;
    }
    const std::int64_t keep_from = oldest_needed_t - 1'000'000;
    if (to.size() > 8192 && to.front().t < keep_from) {
      const auto it = std::lower_bound(to.begin(), to.end(), keep_from, [](const Sample& x, std::int64_t v) { return x.t < v; });
      if (static_cast<std::size_t>(it - to.begin()) > to.size() / 2) to.erase(to.begin(), it);
    }
    release();
  }

  void finish() {
    if (!pending.empty()) {
      feed(pending);
      pending.clear();
    }
    slicer.flush_parts([this](const SliceEnd& s) { end_slice(s); });
    if (worker) worker->wait();
  }

  // ---- back half ----

  void process() {
    const auto start = Clock::now();
    SliceResult r;
    r.t_us = job.slice.mid_time();
    r.window_us = job.slice.duration();
    r.events = job.slice.events;
    r.accumulate_ms = job.accumulate_ms;

    const bool have_flow = flow.process(edges, r.t_us, flow_field, kept);
    const SparseFlowTiming& ft = flow.last_timing();
    r.detect_ms = ft.detect_ms;
    r.pyramid_ms = ft.pyramid_ms;
    r.track_ms = ft.track_ms + ft.filter_ms;
    r.features = flow_field.vectors.size();
    r.vectors = kept.size();
    derotated.clear();

    std::optional<double> raw;
    if (r.events == 0) {
      r.skip_reason = "no events";
    } else if (!have_flow) {
      r.skip_reason = processed_any ? "no features" : "first slice";
    } else if (kept.empty()) {
      r.skip_reason = "no vectors";
    } else if (!job.rotation) {
      r.skip_reason = "no imu";
    } else {
      auto t = Clock::now();
      derotator->derotate(flow_field, kept, *job.rotation, derotated);
      r.mean_flow_px = derotated.mean_displacement_px();
      r.derotate_ms = ms_between(t, Clock::now());
      if (!job.telemetry) {
        r.skip_reason = "no telemetry";
      } else {
        t = Clock::now();
        const TelemetrySample& state = *job.telemetry;
        const double speed = config.use_groundspeed && state.groundspeed ? *state.groundspeed : state.airspeed;
        const AltitudeEstimate e = estimator.estimate(derotated, {speed, state.roll, state.pitch});
        r.estimate_ms = ms_between(t, Clock::now());
        raw = e.altitude_m;
        if (!raw) r.skip_reason = "unobservable";
      }
    }
    processed_any = true;
    r.altitude_raw_m = raw;
    const FilteredAltitude f = filter.update(r.t_us, raw);
    r.altitude_m = f.altitude_m;
    r.held = f.held;

    if (config.adaptive_slicing && !derotated.vectors.empty()) next_window_us = adaptive.update(r.mean_flow_px);

    r.process_ms = r.accumulate_ms + ms_between(start, Clock::now());
    r.slack_ms = static_cast<double>(r.window_us) * 1e-3 - r.process_ms;
    if (callback) callback(r);
  }
};

void set_threads(PipelineConfig& config, int threads) {
  if (threads < 1) throw ConfigError("threads must be >= 1, got " + std::to_string(threads));
  config.accumulate_beside_flow = threads >= 2;
  config.flow.pipelined = threads >= 3;
}

int opencv_threads_for(int threads) noexcept { return std::max(1, threads - 1); }

Pipeline::Pipeline(PipelineConfig config, const CameraModel& camera, Callback on_slice)
    : state_(std::make_unique<State>(std::move(config), camera, std::move(on_slice))) {}
Pipeline::~Pipeline() = default;

void Pipeline::push_events(EventView events) { state_->push_events(events); }
void Pipeline::push_imu(std::span<const ImuSample> s) { state_->append(state_->imu, s, "imu"); }
void Pipeline::push_telemetry(std::span<const TelemetrySample> s) { state_->append(state_->telemetry, s, "telemetry"); }

void Pipeline::finish() { state_->finish(); }

const PipelineConfig& Pipeline::config() const noexcept { return state_->config; }
const cv::Mat& Pipeline::edge_image() const noexcept { return state_->edges; }
const FlowField& Pipeline::flow() const noexcept { return state_->flow_field; }
const std::vector<std::uint32_t>& Pipeline::kept() const noexcept { return state_->kept; }

}  // namespace evalt
