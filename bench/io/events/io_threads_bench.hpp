#pragma once
// What the readers' io_threads benchmarks share: the events read, told apart by a digest, so
// that a benchmark at several threads proves it read the same as at one; and the files named
// by an environment variable (a simulated flight is too slow to make inside a benchmark).

#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "evalt/core/event.hpp"
#include "evalt/io/events/event_file.hpp"

namespace evalt::bench {

/// The count and an FNV-1a digest of every event a reader hands out.
struct EventDigest {
  std::int64_t count = 0;
  std::uint64_t hash = 14695981039346656037ull;
  void add(EventView batch) noexcept {
    count += static_cast<std::int64_t>(batch.size());
    for (const Event& e : batch) {
      const std::uint64_t fields[] = {static_cast<std::uint64_t>(e.t), e.x, e.y, e.polarity};
      for (std::uint64_t f : fields) hash = (hash ^ f) * 1099511628211ull;
    }
  }
  bool operator==(const EventDigest&) const = default;
};

/// Times reading every event of `path` at `state.range(0)` io threads, once it has read what
/// one thread reads.
inline void run_io_threads(benchmark::State& state, const std::filesystem::path& path) {
  const auto read = [&](int io_threads, EventDigest* digest) {
    EventFileReader reader(path, {.io_threads = io_threads});
    EventBuffer batch;
    while (reader.read(batch)) {
      if (digest != nullptr) digest->add(batch);
    }
    benchmark::DoNotOptimize(batch.data());
  };
  const int threads = static_cast<int>(state.range(0));
  EventDigest one, many;
  read(1, &one);
  read(threads, &many);
  if (!(one == many)) throw std::logic_error("the events differ at io_threads " + std::to_string(threads));
  for (auto _ : state) read(threads, nullptr);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * one.count);
  state.counters["events"] = static_cast<double>(one.count);
}

/// Registers `run_io_threads` as `name` at 1 and 2 io threads, on the file `file` gives when
/// the benchmark runs (one made on first use), timed by the wall clock: the CPU time of the
/// calling thread alone would flatter the threads.
inline void register_io_threads(const std::string& name, std::function<std::filesystem::path()> file) {
  benchmark::RegisterBenchmark(name.c_str(),
                               [file = std::move(file)](benchmark::State& state) { run_io_threads(state, file()); })
      ->Arg(1)
      ->Arg(2)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
}

/// The files listed, separated by ':', in environment variable `name` (none when unset).
inline std::vector<std::filesystem::path> files_from_env(const char* name) {
  std::vector<std::filesystem::path> files;
  const char* value = std::getenv(name);
  std::stringstream list(value != nullptr ? value : "");
  for (std::string f; std::getline(list, f, ':');) {
    if (!f.empty()) files.emplace_back(f);
  }
  return files;
}

}  // namespace evalt::bench
