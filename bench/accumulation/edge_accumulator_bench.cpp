// Edge-image accumulation at 640x480, against the plain loop it must stay close to, and a
// structure-of-arrays variant that measures whether another event layout would pay; and the
// event time image beside it (what `tracker.local_event_times` adds per slice), of every event
// or of one in 3 (`tracker.event_times_per_pixel` at 400 MEPS).
#include "evalt/accumulation/edge_accumulator.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <stdexcept>

#include <opencv2/core.hpp>

#include "bench_events.hpp"
#include "evalt/accumulation/event_time_image.hpp"

namespace {

using evalt::bench::Layout;

void check_image(const cv::Mat& image, std::size_t n) {
  if (n > 0 && cv::countNonZero(image) == 0) throw std::logic_error("benchmark produced an empty edge image");
}

void BM_EdgeAccumulator(benchmark::State& state, Layout layout) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto events = evalt::bench::make_events(n, layout);
  evalt::EdgeAccumulator accumulator({.resolution = {640, 480}});
  cv::Mat image;
  for (auto _ : state) {
    accumulator.accumulate(events, image);
    benchmark::DoNotOptimize(image.data);
    benchmark::ClobberMemory();
  }
  check_image(image, n);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(n));
}

/// The edge image and the event time image of the same slice, both cleared and filled in one
/// pass over the events (as the pipeline does), the time image keeping one event in `stride`
/// (as the pipeline's does on a busy sensor).
void BM_EdgesAndEventTimes(benchmark::State& state, Layout layout, std::uint64_t stride) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto events = evalt::bench::make_events(n, layout);
  evalt::EdgeAccumulator accumulator({.resolution = {640, 480}});
  evalt::EventTimeImage times;
  cv::Mat image;
  for (auto _ : state) {
    accumulator.reset(image);
    times.reset({640, 480}, events.empty() ? 0 : events.front().t, stride);
    accumulator.add(events, image, &times);
    benchmark::DoNotOptimize(image.data);
    benchmark::ClobberMemory();
  }
  check_image(image, n);
  if (n > 0 && !times.mean_time_us({320, 240}, 320, 1)) throw std::logic_error("benchmark produced no event times");
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(n));
}

/// The baseline: 16-byte events added into a saturating 8-bit image, no checks, no clearing
/// beyond one memset.
void BM_PlainLoop(benchmark::State& state, Layout layout) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto events = evalt::bench::make_events(n, layout);
  cv::Mat image(480, 640, CV_8UC1);
  for (auto _ : state) {
    std::fill_n(image.data, 640 * 480, std::uint8_t{0});
    std::uint8_t* base = image.data;
    for (const auto& e : events) {
      std::uint8_t* p = base + e.y * 640 + e.x;
      const int v = *p + 100;
      *p = static_cast<std::uint8_t>(v > 255 ? 255 : v);
    }
    benchmark::DoNotOptimize(image.data);
    benchmark::ClobberMemory();
  }
  check_image(image, n);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(n));
}

/// The same plain loop reading x and y from separate arrays (structure of arrays).
void BM_PlainLoopSoA(benchmark::State& state, Layout layout) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto events = evalt::bench::make_events(n, layout);
  std::vector<std::uint16_t> xs(n), ys(n);
  for (std::size_t i = 0; i < n; ++i) {
    xs[i] = events[i].x;
    ys[i] = events[i].y;
  }
  cv::Mat image(480, 640, CV_8UC1);
  for (auto _ : state) {
    std::fill_n(image.data, 640 * 480, std::uint8_t{0});
    std::uint8_t* base = image.data;
    for (std::size_t i = 0; i < n; ++i) {
      std::uint8_t* p = base + ys[i] * 640 + xs[i];
      const int v = *p + 100;
      *p = static_cast<std::uint8_t>(v > 255 ? 255 : v);
    }
    benchmark::DoNotOptimize(image.data);
    benchmark::ClobberMemory();
  }
  check_image(image, n);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(n));
}

void slice_sizes(benchmark::internal::Benchmark* b) {
  for (const int n : {1'000, 10'000, 100'000, 400'000, 1'000'000}) b->Arg(n);
}

}  // namespace

BENCHMARK_CAPTURE(BM_EdgeAccumulator, uniform, Layout::uniform)->Apply(slice_sizes);
BENCHMARK_CAPTURE(BM_EdgeAccumulator, clustered, Layout::clustered)->Apply(slice_sizes);
BENCHMARK_CAPTURE(BM_EdgesAndEventTimes, uniform, Layout::uniform, 1)->Apply(slice_sizes);
BENCHMARK_CAPTURE(BM_EdgesAndEventTimes, clustered, Layout::clustered, 1)->Apply(slice_sizes);
BENCHMARK_CAPTURE(BM_EdgesAndEventTimes, clustered_one_in_3, Layout::clustered, 3)->Apply(slice_sizes);
BENCHMARK_CAPTURE(BM_PlainLoop, uniform, Layout::uniform)->Apply(slice_sizes);
BENCHMARK_CAPTURE(BM_PlainLoop, clustered, Layout::clustered)->Apply(slice_sizes);
BENCHMARK_CAPTURE(BM_PlainLoopSoA, uniform, Layout::uniform)->Apply(slice_sizes);
BENCHMARK_CAPTURE(BM_PlainLoopSoA, clustered, Layout::clustered)->Apply(slice_sizes);
