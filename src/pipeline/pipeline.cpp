// The scheduler: slicing, accumulation and sensor lookup on the caller's thread (the front
// half), the SliceEstimator on the caller's thread or on the worker (the back half).
#include "evalt/pipeline/pipeline.hpp"

#include <algorithm>
#include <limits>
#include <optional>
#include <utility>

#include <opencv2/core.hpp>

#include "evalt/accumulation/edge_accumulator.hpp"
#include "evalt/accumulation/event_sampler.hpp"
#include "evalt/accumulation/shed_controller.hpp"
#include "evalt/core/stopwatch.hpp"
#include "evalt/pipeline/sensor_sync.hpp"
#include "evalt/pipeline/slice_estimator.hpp"
#include "evalt/pipeline/threaded_job_runner.hpp"
#include "evalt/slicing/slicer.hpp"
#include "pipeline/shared_accumulation.hpp"
#include "pipeline/worker_thread.hpp"

namespace evalt {

/// What the front half hands the back half for one slice.
struct SliceJob {
  SliceInput input;  ///< its events_used always set
  double accumulate_ms = 0;
};

struct Pipeline::State {
  PipelineConfig config;
  Callback callback;

  // Front half: only the caller's thread touches these.
  Slicer slicer;
  EdgeAccumulator accumulator;
  EventSampler sampler;      // load shedding, when the config sheds
  double events_per_us = 0;  // the last slice's rate: the next one's expected events
  SensorSync sensors;
  EventBuffer pending;  // events waiting for the sensors
  std::int64_t latest_event_t = std::numeric_limits<std::int64_t>::min();
  std::optional<std::int64_t> previous_mid;
  cv::Mat accumulating;  // the edge image of the slice in progress
  bool image_started = false;
  cv::Mat helper_image;  // the worker's share of it, when it helps
  bool helper_started = false;
  // With tracker.local_event_times: the same slices' event times, beside each image.
  const bool event_times = config.flow.local_event_times;
  EventTimeImage accumulating_times, helper_times, job_times;
  EventTimeImage* times(EventTimeImage& image) { return event_times ? &image : nullptr; }
  void reset_times(EventTimeImage& image, std::int64_t origin_us) {
    if (event_times) image.reset(config.accumulator.resolution, origin_us, times_stride);
  }
  std::uint64_t times_stride = 1;  // one event in this many keeps its time: set by the last slice
  std::uint64_t slice_events = 0;  // the slice's events added so far
  /// About `tracker.event_times_per_pixel` times a pixel from a slice of `events` (those its
  /// images took) on the next.
  std::uint64_t event_time_stride(std::uint64_t events) const {
    const double budget = config.flow.event_times_per_pixel * config.accumulator.resolution.area();
    const double k = budget > 0 ? static_cast<double>(events) / budget : 0;
    return k >= 2 ? static_cast<std::uint64_t>(std::min(k, static_cast<double>(EventTimeImage::max_stride))) : 1;
  }
  detail::SharedAccumulation shared;
  std::function<void()> help_job = [this] { shared.help(); };
  double accumulate_ms = 0;

  // Back half: the worker's while it runs; the caller's between `wait` and `start`.
  SliceEstimator estimator;
  SliceJob job;
  cv::Mat edges;                               // the job's edge image
  std::optional<std::int64_t> next_window_us;  // the adaptive slicer's decision on the job
  std::optional<ShedController> shed_control;  // with `auto_shedding`
  std::optional<std::size_t> next_cap;         // its decision on the job

  // Threads, last: stopped before the rest goes.
  std::unique_ptr<ThreadedJobRunner> detect_beside;  // corner detection beside tracking
  std::unique_ptr<detail::WorkerThread> worker;      // the back half beside the front half

  State(PipelineConfig c, const CameraModel& camera, Callback cb)
      : config(prepared_for(std::move(c), camera)),
        callback(std::move(cb)),
        slicer(config.slicer),
        accumulator(config.accumulator),
        sampler(config.shedding),
        sensors(config.sensors, {camera.R_cam_imu, config.gyro_bias}),
        estimator(config, camera) {
    if (config.auto_shedding) {
      // A binning the config sets is the user's (a large sensor): shedding leaves it alone.
      ShedControllerConfig control = config.shed_control;
      control.binning = control.binning && config.flow.binning == 1;
      shed_control.emplace(control, config.flow.features.max_corners);
      sampler.set_max_events(shed_control->cap());
    }
    if (config.threads.detect_beside_track) detect_beside = std::make_unique<ThreadedJobRunner>();
    if (config.threads.accumulate_beside_flow) {
      worker = std::make_unique<detail::WorkerThread>([this] {
        process();
        shared.help();  // the batch the caller's thread is accumulating meanwhile, if any
      });
    }
  }

  // ---- front half ----

  void add_events(EventView part) {
    const Stopwatch watch;
    if (!image_started) {
      accumulator.reset(accumulating);
      reset_times(accumulating_times, part.empty() ? 0 : part.front().t);
      image_started = true;
      slice_events = 0;
      if (sheds(config))
        sampler.begin_slice(events_per_us * static_cast<double>(slicer.window_us()), slicer.window_us());
    }
    if (sheds(config)) {
      // A subset that depends on no split.
      // The sampler counts the slice's events itself, for the time image's stride.
      accumulator.add(part, sampler, accumulating, times(accumulating_times));
      accumulate_ms += watch.ms();
      return;
    }
    // Large batches are shared with the worker while it is free of the flow (count images add
    // up, so the image does not depend on the split); the worker joins one that is under way
    // as soon as it has finished the previous slice.
    const std::size_t split_from = config.threads.split_accumulation_from;
    if (worker && config.accumulator.encoding == EdgeEncoding::count && split_from > 0 && part.size() >= split_from) {
      if (!helper_started) {
        accumulator.reset(helper_image);
        reset_times(helper_times, accumulating_times.origin_us());
        helper_started = true;
      }
      if (worker->idle()) {
        worker->wait();  // returns at once: collects nothing, but keeps start's contract
        worker->start(help_job);
      }
      shared.accumulate(accumulator, part, accumulating, helper_image, times(accumulating_times), times(helper_times),
                        slice_events);
    } else {
      accumulator.add(part, accumulating, times(accumulating_times), slice_events);
    }
    slice_events += part.size();
    accumulate_ms += watch.ms();
  }

  void end_slice(const SliceEnd& slice) {
    if (!image_started) {  // an empty slice: a blank image
      accumulator.reset(accumulating);
      reset_times(accumulating_times, slice.t_begin);
    }
    if (helper_started) {
      const Stopwatch watch;
      cv::add(accumulating, helper_image, accumulating);  // saturating, as accumulation is
      if (event_times) accumulating_times.add(helper_times);
      helper_started = false;
      accumulate_ms += watch.ms();
    }
    SliceJob next;
    next.input.slice = slice;
    next.accumulate_ms = accumulate_ms;
    next.input.events_used = !sheds(config) ? slice.events : image_started ? sampler.used() : 0;
    times_stride = event_time_stride(next.input.events_used.value_or(0));
    if (slice.duration() > 0) events_per_us = static_cast<double>(slice.events) / static_cast<double>(slice.duration());
    const std::int64_t mid = slice.mid_time();
    if (previous_mid) next.input.rotation = sensors.rotation(*previous_mid, mid);
    // The attitude and the velocity over the flow's interval: at its middle.
    next.input.flight_state = sensors.flight_state(previous_mid ? *previous_mid + (mid - *previous_mid) / 2 : mid);
    if (config.gyro_bias_estimation.enabled) next.input.attitude_at_end = sensors.flight_state(mid);
    sensors.forget_before(previous_mid.value_or(mid));
    previous_mid = mid;
    image_started = false;
    accumulate_ms = 0;

    // The back half must be done with the previous slice before its inputs are replaced.
    if (worker) worker->wait();
    apply_window_decision();  // with the worker: slice i - 1's decision, for slice i + 1
    job = next;
    std::swap(edges, accumulating);  // no copy, and no allocation once both have been used
    std::swap(job_times, accumulating_times);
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
    if (next_cap) sampler.set_max_events(*std::exchange(next_cap, std::nullopt));
  }

  void feed(EventView events) {
    slicer.push_parts(
        events, [this](EventView part) { add_events(part); }, [this](const SliceEnd& s) { end_slice(s); });
  }

  void release() {
    if (pending.empty()) return;
    const std::int64_t ready = sensors.events_ready_until(latest_event_t);
    const auto cut =
        std::upper_bound(pending.begin(), pending.end(), ready, [](std::int64_t t, const Event& e) { return t < e.t; });
    if (cut == pending.begin()) return;
    const auto n = static_cast<std::size_t>(cut - pending.begin());
    feed(EventView(pending).subspan(0, n));
    pending.erase(pending.begin(), cut);
  }

  void push_events(EventView events) {
    if (events.empty()) return;
    latest_event_t = std::max(latest_event_t, events.back().t);
    if (pending.empty() && sensors.ready_until() >= events.back().t) {
      feed(events);  // the offline case: no copy
      return;
    }
    pending.insert(pending.end(), events.begin(), events.end());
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
    const Stopwatch watch;
    SliceOutcome outcome = estimator.process(edges, job.input, detect_beside.get(), times(job_times));
    SliceResult& r = outcome.result;
    next_window_us = outcome.next_window_us;
    r.accumulate_ms = job.accumulate_ms;
    r.process_ms = r.accumulate_ms + watch.ms();
    r.slack_ms = static_cast<double>(r.window_us) * 1e-3 - r.process_ms;
    r.events_used = job.input.events_used.value_or(r.events);
    if (shed_control) {
      next_cap = shed_control->update({static_cast<double>(r.window_us) * 1e-3, r.accumulate_ms,
                                       r.process_ms - r.accumulate_ms, r.events, r.events_used, r.track_ms, r.features},
                                      config.threads.accumulate_beside_flow);
      estimator.set_corner_budget(shed_control->corner_budget());  // the back half's own: no race
      if (shed_control->config().binning) estimator.set_binning(shed_control->binning());
    }
    if (callback) callback(r);
  }
};

Pipeline::Pipeline(PipelineConfig config, const CameraModel& camera, Callback on_slice)
    : state_(std::make_unique<State>(std::move(config), camera, std::move(on_slice))) {}
Pipeline::~Pipeline() = default;

void Pipeline::push_events(EventView events) { state_->push_events(events); }
void Pipeline::push_imu(std::span<const ImuSample> s) {
  state_->sensors.push_imu(s);
  state_->release();
}
void Pipeline::push_telemetry(std::span<const TelemetrySample> s) {
  state_->sensors.push_telemetry(s);
  state_->release();
}

void Pipeline::finish() { state_->finish(); }

const PipelineConfig& Pipeline::config() const noexcept { return state_->config; }
const cv::Mat& Pipeline::edge_image() const noexcept { return state_->edges; }
const FlowField& Pipeline::flow() const noexcept { return state_->estimator.flow(); }
const std::vector<std::uint32_t>& Pipeline::kept() const noexcept { return state_->estimator.kept(); }
const DerotatedFlow& Pipeline::derotated() const noexcept { return state_->estimator.derotated(); }

}  // namespace evalt
