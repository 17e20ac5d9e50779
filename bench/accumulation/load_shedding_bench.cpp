// Load shedding: one 10 ms slice at 640x480 accumulated through the EventSampler, at 100 to
// 2000 MEPS, fed in 1 ms packets as a driver delivers them. Items are the slice's events, so
// items/s is the input rate the accumulation sustains; the run length says whether taking
// whole cache lines pays (run 4) against single events (run 1).
#include <benchmark/benchmark.h>

#include <map>

#include <opencv2/core.hpp>

#include "bench_events.hpp"
#include "evalt/accumulation/edge_accumulator.hpp"
#include "evalt/accumulation/event_sampler.hpp"

namespace {

constexpr std::int64_t window_us = 10'000;

/// A slice's events at `meps`, made once per rate (2000 MEPS is 320 MB).
const evalt::EventBuffer& slice_at(int meps) {
  static std::map<int, evalt::EventBuffer> made;
  auto [it, fresh] = made.try_emplace(meps);
  if (fresh) {
    it->second = evalt::bench::make_events(static_cast<std::size_t>(meps) * window_us, evalt::bench::Layout::clustered,
                                           640, 480, meps);
  }
  return it->second;
}

void BM_ShedSlice(benchmark::State& state) {
  const auto meps = static_cast<int>(state.range(0));
  const auto cap = static_cast<std::size_t>(state.range(1));
  const auto run = static_cast<std::size_t>(state.range(2));
  const evalt::EventBuffer& events = slice_at(meps);
  const std::size_t packet = static_cast<std::size_t>(meps) * 1000;
  evalt::EdgeAccumulator accumulator({.resolution = {640, 480}});
  evalt::EventSampler sampler({.max_events = cap, .run = run});
  cv::Mat image;
  for (auto _ : state) {
    accumulator.reset(image);
    sampler.begin_slice(static_cast<double>(events.size()), window_us);
    for (std::size_t i = 0; i < events.size(); i += packet) {
      accumulator.add(evalt::EventView(events).subspan(i, std::min(packet, events.size() - i)), sampler, image);
    }
    benchmark::DoNotOptimize(image.data);
    benchmark::ClobberMemory();
  }
  state.counters["used"] = static_cast<double>(sampler.used());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(events.size()));
}

void cases(benchmark::internal::Benchmark* b) {
  for (const int meps : {100, 500, 1000, 2000}) {
    b->Args({meps, 0, 4});  // every event: the baseline
    for (const int cap : {250'000, 1'000'000}) {
      for (const int run : {1, 4, 16}) b->Args({meps, cap, run});
    }
  }
}

}  // namespace

BENCHMARK(BM_ShedSlice)->ArgNames({"meps", "cap", "run"})->Apply(cases)->Unit(benchmark::kMillisecond);
