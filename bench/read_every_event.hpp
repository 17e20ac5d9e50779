#pragma once
// The file benchmarks' one measured loop: a reader opened on a file and every event read from
// it, in events per second.

#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>

#include "evalt/core/event.hpp"

namespace evalt::bench {

/// Opens `path` with `open(path)` and reads every event with `read(reader, batch)`, once per
/// iteration; throws unless that gives `n_events`. Reports events/s and the file's size in MB.
template <class Open, class Read>
void read_every_event(benchmark::State& state, const std::filesystem::path& path, std::size_t n_events, Open open,
                      Read read) {
  EventBuffer batch;
  std::size_t seen = 0;
  for (auto _ : state) {
    auto reader = open(path);
    seen = 0;
    while (read(reader, batch)) seen += batch.size();
    benchmark::DoNotOptimize(batch.data());
  }
  if (seen != n_events) throw std::logic_error("reader lost events");
  state.counters["MB"] = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(n_events));
}

/// The same for a `Reader` made from the path and read with `read(batch)`.
template <class Reader>
void read_every_event(benchmark::State& state, const std::filesystem::path& path, std::size_t n_events) {
  read_every_event(
      state, path, n_events, [](const std::filesystem::path& p) { return Reader(p); },
      [](Reader& reader, EventBuffer& batch) { return reader.read(batch); });
}

}  // namespace evalt::bench
