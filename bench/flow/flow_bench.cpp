// The flow stage at 640x480 with 150 features: pyramid build, LK, filter, the rescaling by the
// event times, and the whole stage per slice, sequential and pipelined.
#include <benchmark/benchmark.h>

#include <map>
#include <stdexcept>

#include <opencv2/core/utility.hpp>
#include <opencv2/video/tracking.hpp>

#include "evalt/features/gradient_scored_fast.hpp"
#include "evalt/flow/flow_filter.hpp"
#include "evalt/flow/pyr_lk.hpp"
#include "evalt/flow/sparse_flow.hpp"
#include "evalt/pipeline/threaded_job_runner.hpp"
#include "support/synthetic_edges.hpp"

namespace {

using evalt::test::make_warp;
using evalt::test::render;

/// Two consecutive slices of a 10 % fill scene moving 7 px (the adaptive slicer's set point).
struct Pair {
  cv::Mat before, after;
  std::vector<cv::Point2f> corners;
};

const Pair& pair() {
  static const Pair p = [] {
    Pair q;
    const auto scene = evalt::test::random_edge_scene({640, 480}, 0.10, 11);
    q.before = render(scene, {640, 480});
    q.after = render(scene, {640, 480}, make_warp({5, -5}, 0.3, 1.005));
    evalt::GradientScoredFast fast;
    fast.detect(q.before, q.corners);
    if (q.corners.size() != 150) throw std::logic_error("degenerate benchmark scene");
    return q;
  }();
  return p;
}

/// OpenCV parallelises LK over points: range(1) = 1 pins it to one thread, 0 lets it use all.
void set_opencv_threads(benchmark::State& state, int arg) { cv::setNumThreads(state.range(arg) == 1 ? 1 : -1); }

void BM_BuildPyramid(benchmark::State& state) {
  set_opencv_threads(state, 1);
  evalt::PyrLK lk({.window = {static_cast<int>(state.range(0)), static_cast<int>(state.range(0))}});
  evalt::Pyramid pyramid;
  for (auto _ : state) {
    lk.build_pyramid(pair().after, pyramid);
    benchmark::DoNotOptimize(pyramid.levels.data());
  }
  cv::setNumThreads(-1);
}

/// OpenCV's own builder, as the baseline (it stops at 4 levels for a 50 px window at 640x480).
void BM_BuildPyramidOpenCV(benchmark::State& state) {
  set_opencv_threads(state, 1);
  const int win = static_cast<int>(state.range(0));
  std::vector<cv::Mat> pyramid;
  int levels = 0;
  for (auto _ : state) {
    levels = cv::buildOpticalFlowPyramid(pair().after, pyramid, {win, win}, 4, true, cv::BORDER_REFLECT_101,
                                         cv::BORDER_CONSTANT, false);
    benchmark::DoNotOptimize(pyramid.data());
  }
  state.counters["levels"] = levels + 1;
  cv::setNumThreads(-1);
}

void BM_TrackLK(benchmark::State& state) {
  set_opencv_threads(state, 2);
  const int win = static_cast<int>(state.range(0));
  evalt::PyrLK lk({.window = {win, win}, .levels = static_cast<int>(state.range(1))});
  evalt::Pyramid a, b;
  lk.build_pyramid(pair().before, a);
  lk.build_pyramid(pair().after, b);
  evalt::FlowField flow;
  for (auto _ : state) {
    lk.track(a, b, pair().corners, flow);
    benchmark::DoNotOptimize(flow.vectors.data());
  }
  if (flow.tracked_count() < 120) throw std::logic_error("degenerate benchmark: tracks lost");
  cv::setNumThreads(-1);
}

void BM_FlowFilter(benchmark::State& state) {
  evalt::PyrLK lk;
  evalt::Pyramid a, b;
  lk.build_pyramid(pair().before, a);
  lk.build_pyramid(pair().after, b);
  evalt::FlowField flow;
  lk.track(a, b, pair().corners, flow);
  evalt::FlowFilter filter;
  std::vector<std::uint32_t> kept;
  for (auto _ : state) {
    filter.select(flow, kept);
    benchmark::DoNotOptimize(kept.data());
  }
  if (kept.size() < 100) throw std::logic_error("degenerate benchmark: filter dropped most vectors");
}

/// The 150 vectors rescaled to the mid-times by the event times about their ends (LK's 21 px
/// window), every lit pixel of either image one event.
void BM_RescaleToMidTimes(benchmark::State& state) {
  evalt::EventTimeImage from, to;
  const auto fill = [](evalt::EventTimeImage& times, const cv::Mat& image, std::int64_t t) {
    times.reset(image.size(), t);
    evalt::EventBuffer events;
    for (int y = 0; y < image.rows; ++y) {
      for (int x = 0; x < image.cols; ++x) {
        if (image.at<std::uint8_t>(y, x) != 0)
          events.push_back({t + (x + y) % 10'000, static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y), 1});
      }
    }
    times.add(events);
  };
  fill(from, pair().before, 0);
  fill(to, pair().after, 10'000);
  evalt::PyrLK lk({.window = {21, 21}, .levels = 4});
  evalt::Pyramid a, b;
  lk.build_pyramid(pair().before, a);
  lk.build_pyramid(pair().after, b);
  evalt::FlowField field;
  lk.track(a, b, pair().corners, field);
  field.t_from = 5'000;
  field.t_to = 15'000;
  const evalt::FlowField tracked = field;
  for (auto _ : state) {
    state.PauseTiming();
    field = tracked;
    state.ResumeTiming();
    evalt::rescale_to_mid_times(field, from, to, 10, 5);
    benchmark::DoNotOptimize(field.vectors.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(tracked.vectors.size()));
}

/// Whole stage per slice, alternating the two images so every call detects, builds and tracks.
void BM_SparseFlow(benchmark::State& state) {
  set_opencv_threads(state, 1);
  // The thesis' 50x50 LK with 5 levels, or the pipeline's default 21x21 with 4.
  const bool thesis = state.range(2) == 50;
  // Binned 2x2 (what `auto` shedding does on a slow core): FAST and the pyramids on 320x240.
  evalt::SparseFlow flow({.tracker = {.window = thesis ? cv::Size(50, 50) : cv::Size(21, 21), .levels = thesis ? 5 : 4},
                          .binning = static_cast<int>(state.range(3))});
  // Pipelined: FAST beside LK on the scheduler's runner thread (the thesis' two threads).
  evalt::ThreadedJobRunner beside;
  evalt::JobRunner* runner = state.range(0) != 0 ? &beside : nullptr;
  evalt::FlowField field;
  std::vector<std::uint32_t> kept;
  std::int64_t t = 10'000;
  flow.process(pair().after, t, field, kept);  // the first slice has nothing to track from
  std::size_t tracked = 0;
  for (auto _ : state) {
    t += 10'000;
    flow.process((t / 10'000) % 2 ? pair().before : pair().after, t, field, kept, runner);
    tracked = field.tracked_count();
  }
  if (tracked < 100) throw std::logic_error("degenerate benchmark: tracks lost: " + std::to_string(tracked));
  state.counters["detect_ms"] = flow.last_timing().detect_ms;
  state.counters["track_ms"] = flow.last_timing().track_ms;
  cv::setNumThreads(-1);
}

}  // namespace

// (window, opencv threads)
BENCHMARK(BM_BuildPyramid)->Args({50, 1})->Args({50, 0})->Args({21, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BuildPyramidOpenCV)->Args({50, 1})->Args({21, 1})->Unit(benchmark::kMillisecond);
// (window, levels, opencv threads)
BENCHMARK(BM_TrackLK)
    ->Args({50, 5, 1})
    ->Args({50, 5, 0})
    ->Args({31, 5, 1})
    ->Args({21, 5, 1})
    ->Args({21, 4, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FlowFilter)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RescaleToMidTimes)->Unit(benchmark::kMicrosecond);
// (pipelined, opencv threads, LK window, binning)
BENCHMARK(BM_SparseFlow)
    ->Args({0, 1, 50, 1})
    ->Args({1, 1, 50, 1})
    ->Args({0, 0, 50, 1})
    ->Args({1, 0, 50, 1})
    ->Args({0, 1, 21, 1})
    ->Args({1, 1, 21, 1})
    ->Args({0, 1, 21, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
