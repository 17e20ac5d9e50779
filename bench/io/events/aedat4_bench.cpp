// AEDAT4 decode speed: events per second through Aedat4Reader, LZ4 and ZSTD, on one core and
// with io_threads (on our files, the bundled ones, and the files EVALT_BENCH_AEDAT4 lists).
#include "evalt/io/events/aedat4.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <limits>
#include <map>
#include <stdexcept>
#include <utility>

#include "bench_events.hpp"
#include "io_threads_bench.hpp"
#include "read_every_event.hpp"

namespace {

constexpr std::size_t n_events = 4'000'000;

const std::filesystem::path& file_for(evalt::Aedat4Compression c, bool checksums) {
  static std::map<std::pair<evalt::Aedat4Compression, bool>, std::filesystem::path> files;
  auto& p = files[{c, checksums}];
  if (p.empty()) {
    p = std::filesystem::temp_directory_path() /
        ("evalt_bench_" + std::string(evalt::to_string(c)) + (checksums ? "" : "_plain") + ".aedat4");
    // Realistic packets: DV writes one per few milliseconds; at 20 MEPS that is ~20k events.
    evalt::Aedat4Writer writer(p, {.compression = c, .events_per_packet = 20'000, .frame_checksums = checksums});
    writer.write_events(evalt::bench::make_events(n_events, evalt::bench::Layout::clustered));
    writer.close();
  }
  return p;
}

// Our files carry frame checksums, which the reader verifies; DV's do not ("plain").
void BM_Aedat4Decode(benchmark::State& state, evalt::Aedat4Compression c, bool checksums) {
  const auto& path = file_for(c, checksums);
  evalt::bench::read_every_event(
      state, path, n_events, [](const std::filesystem::path& p) { return evalt::Aedat4Reader(p); },
      [](evalt::Aedat4Reader& reader, evalt::EventBuffer& batch) { return reader.read_events(batch); });
}

void BM_Aedat4Encode(benchmark::State& state, evalt::Aedat4Compression c) {
  const auto events = evalt::bench::make_events(1'000'000, evalt::bench::Layout::clustered);
  const auto path = std::filesystem::temp_directory_path() / "evalt_bench_encode.aedat4";
  for (auto _ : state) {
    evalt::Aedat4Writer writer(path, {.compression = c});
    writer.write_events(events);
    writer.close();
  }
  std::filesystem::remove(path);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * 1'000'000);
}

// The decoding rate of a file's packets, without opening it: one reader reads every event again
// and again (a seek back to the start between rounds). A small file's open costs about a tenth
// of its reading, done before any thread can help.
void BM_Aedat4Reread(benchmark::State& state, const std::filesystem::path& path) {
  evalt::Aedat4Reader reader(path, {.io_threads = static_cast<int>(state.range(0))});
  evalt::EventBuffer batch;
  std::int64_t events = 0;
  for (auto _ : state) {
    reader.seek_events(std::numeric_limits<std::int64_t>::min());
    while (reader.read_events(batch)) events += static_cast<std::int64_t>(batch.size());
  }
  state.SetItemsProcessed(events);
}

void register_reread(const std::string& name, const std::filesystem::path& path) {
  benchmark::RegisterBenchmark(name.c_str(), [path](benchmark::State& state) { BM_Aedat4Reread(state, path); })
      ->Arg(1)
      ->Arg(2)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
}

const bool threaded_benchmarks_registered = [] {
  using evalt::Aedat4Compression;
  evalt::bench::register_io_threads("BM_Aedat4Threads/lz4", [] { return file_for(Aedat4Compression::lz4, true); });
  evalt::bench::register_io_threads("BM_Aedat4Threads/zstd", [] { return file_for(Aedat4Compression::zstd, true); });
  evalt::bench::register_io_threads("BM_Aedat4Threads/flight-tiny", [] {
    return std::filesystem::path(EVALT_DATA_DIR) / "flight-tiny" / "events.aedat4";
  });
  evalt::bench::register_io_threads("BM_Aedat4Threads/davis346", [] {
    return std::filesystem::path(EVALT_DATA_DIR) / "davis346-aestream" / "davis.aedat4";
  });
  const std::filesystem::path data(EVALT_DATA_DIR);
  register_reread("BM_Aedat4Reread/flight-tiny", data / "flight-tiny" / "events.aedat4");
  register_reread("BM_Aedat4Reread/davis346", data / "davis346-aestream" / "davis.aedat4");
  for (const auto& p : evalt::bench::files_from_env("EVALT_BENCH_AEDAT4")) {
    evalt::bench::register_io_threads("BM_Aedat4Threads/" + p.string(), [p] { return p; });
  }
  return true;
}();

}  // namespace

BENCHMARK_CAPTURE(BM_Aedat4Decode, none, evalt::Aedat4Compression::none, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Aedat4Decode, lz4, evalt::Aedat4Compression::lz4, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Aedat4Decode, lz4_plain, evalt::Aedat4Compression::lz4, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Aedat4Decode, zstd, evalt::Aedat4Compression::zstd, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Aedat4Decode, zstd_plain, evalt::Aedat4Compression::zstd, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Aedat4Encode, lz4, evalt::Aedat4Compression::lz4)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Aedat4Encode, zstd, evalt::Aedat4Compression::zstd)->Unit(benchmark::kMillisecond);
