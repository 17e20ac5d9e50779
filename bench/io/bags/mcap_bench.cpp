// Reading a 100 MiB MCAP file of 64 KiB CDR payloads (an event camera's EventArray messages
// are of that size) from the page cache: chunks of 1 MiB, uncompressed and zstd. Reports the
// payload bytes/s and messages/s of McapFile::next over the whole file.
#include "evalt/io/bags/mcap.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include <unistd.h>

#include "io/bags/mcap_test_writer.hpp"

namespace {

namespace fs = std::filesystem;
using evalt::test_mcap::Bytes;

constexpr std::size_t payload_bytes = 64 * 1024;
constexpr int message_count = 1600;  // 100 MiB
constexpr int messages_per_chunk = 16;

/// Payloads of a slow counter with every eighth byte random (zstd shrinks the file about 7 times).
fs::path bench_file(const std::string& compression) {
  const fs::path path = fs::temp_directory_path() / ("evalt-mcap-bench-" + std::to_string(::getpid()) + "-" +
                                                     (compression.empty() ? "none" : compression) + ".mcap");
  if (fs::exists(path)) return path;
  evalt::test_mcap::FileBuilder f;
  f.append(evalt::test_mcap::schema(1, "dvs_msgs/msg/EventArray", ""));
  f.append(evalt::test_mcap::channel(1, 1, "/dvs/events"));
  std::uint32_t state = 12345;
  Bytes records;
  for (int i = 0; i < message_count; ++i) {
    Bytes payload(payload_bytes);
    payload[1] = 1;
    for (std::size_t j = 4; j < payload.size(); ++j) {
      state = state * 1664525u + 1013904223u;
      payload[j] = static_cast<std::uint8_t>(j % 8 == 0 ? state >> 24 : i + j / 64);
    }
    const Bytes m =
        evalt::test_mcap::message(1, static_cast<std::uint32_t>(i), 1000 + static_cast<std::uint64_t>(i), payload);
    records.insert(records.end(), m.begin(), m.end());
    if ((i + 1) % messages_per_chunk == 0) {
      f.append_chunk(evalt::test_mcap::chunk(records, compression), {1}, compression);
      records.clear();
    }
  }
  f.counts = {{1, message_count}};
  f.messages = message_count;
  evalt::test_mcap::write_file(path, f.finish(true, 1000, 1000 + message_count - 1));
  return path;
}

void read_mcap(benchmark::State& state, const std::string& compression) {
  const fs::path path = bench_file(compression);
  std::int64_t bytes = 0, messages = 0;
  for (auto _ : state) {
    evalt::McapFile file(path);
    evalt::BagMessage m;
    while (file.next(m)) {
      bytes += static_cast<std::int64_t>(m.payload.size());
      ++messages;
      benchmark::DoNotOptimize(m.payload.data());
    }
  }
  state.SetBytesProcessed(bytes);
  state.SetItemsProcessed(messages);
  state.counters["file_MiB"] = static_cast<double>(fs::file_size(path)) / (1 << 20);
}

/// Removes the benchmark's files at exit.
struct Cleanup {
  ~Cleanup() {
    for (const char* c : {"none", "zstd"}) {
      std::error_code ec;
      fs::remove(fs::temp_directory_path() / ("evalt-mcap-bench-" + std::to_string(::getpid()) + "-" + c + ".mcap"),
                 ec);
    }
  }
} cleanup;

void BM_McapUncompressed(benchmark::State& state) { read_mcap(state, ""); }
void BM_McapZstd(benchmark::State& state) { read_mcap(state, "zstd"); }
BENCHMARK(BM_McapUncompressed)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_McapZstd)->Unit(benchmark::kMillisecond);

}  // namespace
