// Slicer throughput: events per second through each mode, batches as a reader hands them out.
#include "evalt/slicing/slicer.hpp"

#include <benchmark/benchmark.h>

#include <stdexcept>

#include <opencv2/core.hpp>

#include "bench_events.hpp"
#include "evalt/accumulation/edge_accumulator.hpp"

namespace {

void BM_Slicer(benchmark::State& state, evalt::Slicer::Mode mode) {
  const std::size_t n = 4'000'000;  // 200 ms at 20 MEPS
  const auto events = evalt::bench::make_events(n, evalt::bench::Layout::clustered, 640, 480, 20.0);
  evalt::Slicer::Config config;
  config.mode = mode;
  config.window_us = 10'000;
  config.event_count = 200'000;
  const std::size_t batch = static_cast<std::size_t>(state.range(0));
  std::int64_t slices = 0, sliced = 0;
  for (auto _ : state) {
    evalt::Slicer slicer(config);
    slices = sliced = 0;
    auto sink = [&](const evalt::Slice& s) {
      ++slices;
      sliced += static_cast<std::int64_t>(s.events.size());
      benchmark::DoNotOptimize(s.events.data());
    };
    for (std::size_t i = 0; i < n; i += batch) {
      slicer.push(evalt::EventView(events).subspan(i, std::min(batch, n - i)), sink);
    }
    slicer.flush(sink);
  }
  if (slices < 10 || sliced != static_cast<std::int64_t>(n)) throw std::logic_error("degenerate slicing");
  state.counters["slices"] = static_cast<double>(slices);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(n));
}

/// The pipeline's front half, slicing into 10 ms windows and accumulating 640x480 edge images,
/// at 100 MEPS in 1 ms packets: `gather` copies each slice spanning packets into one buffer
/// before accumulating it; `parts` accumulates the packets' views as they come.
void BM_SliceAndAccumulate(benchmark::State& state, bool parts) {
  const std::size_t n = 8'000'000;  // 80 ms at 100 MEPS
  const auto events = evalt::bench::make_events(n, evalt::bench::Layout::clustered, 640, 480, 100.0);
  evalt::Slicer::Config config;
  config.window_us = 10'000;
  const evalt::EdgeAccumulator accumulator({.resolution = {640, 480}});
  cv::Mat image;
  const std::size_t packet = 100'000;  // 1 ms
  std::int64_t slices = 0;
  for (auto _ : state) {
    evalt::Slicer slicer(config);
    slices = 0;
    bool started = false;
    for (std::size_t i = 0; i < n; i += packet) {
      const evalt::EventView batch = evalt::EventView(events).subspan(i, std::min(packet, n - i));
      if (parts) {
        slicer.push_parts(
            batch,
            [&](evalt::EventView part) {
              if (!started) accumulator.reset(image);
              started = true;
              accumulator.add(part, image);
            },
            [&](const evalt::SliceEnd&) {
              started = false;
              ++slices;
              benchmark::DoNotOptimize(image.data);
            });
      } else {
        slicer.push(batch, [&](const evalt::Slice& s) {
          accumulator.accumulate(s.events, image);
          ++slices;
          benchmark::DoNotOptimize(image.data);
        });
      }
    }
  }
  if (slices < 5) throw std::logic_error("degenerate slicing");
  state.counters["slices"] = static_cast<double>(slices);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(n));
}

}  // namespace

BENCHMARK_CAPTURE(BM_SliceAndAccumulate, gather, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SliceAndAccumulate, parts, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Slicer, time, evalt::Slicer::Mode::time_window)
    ->Arg(65536)
    ->Arg(4096)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Slicer, count, evalt::Slicer::Mode::event_count)->Arg(65536)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Slicer, area, evalt::Slicer::Mode::area_count)->Arg(65536)->Unit(benchmark::kMillisecond);
