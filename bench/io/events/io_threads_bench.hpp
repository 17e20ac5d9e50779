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
#include <vector>

#include "evalt/core/event.hpp"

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

/// Reads every event of a file at `io_threads`, adding them to `digest` unless it is null.
using ThreadedRead = std::function<void(int io_threads, EventDigest* digest)>;

/// Times `read` at `state.range(0)` io threads, once it has read what one thread reads.
inline void run_io_threads(benchmark::State& state, const ThreadedRead& read) {
  const int threads = static_cast<int>(state.range(0));
  EventDigest one, many;
  read(1, &one);
  read(threads, &many);
  if (!(one == many)) throw std::logic_error("the events differ at io_threads " + std::to_string(threads));
  for (auto _ : state) read(threads, nullptr);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * one.count);
  state.counters["events"] = static_cast<double>(one.count);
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
