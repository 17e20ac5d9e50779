// Parsing speed of the text event readers, events per second on one core, and from files with
// io_threads (ours, and those EVALT_BENCH_TEXT lists).
#include "evalt/io/events/csv_event_reader.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "bench_events.hpp"
#include "evalt/io/events/csv_event_writer.hpp"
#include "io_threads_bench.hpp"

namespace {

std::string make_csv(std::size_t n) {
  // Realistic timestamps: 16-digit epoch microseconds as DV recordings have them.
  auto events = evalt::bench::make_events(n, evalt::bench::Layout::clustered);
  for (auto& e : events) e.t += 1633953690975950;
  std::string text = "t,x,y,p\n";
  for (const auto& e : events) {
    text += std::to_string(e.t) + ',' + std::to_string(e.x) + ',' + std::to_string(e.y) + ',' +
            (e.polarity ? '1' : '0') + '\n';
  }
  return text;
}

std::string make_txt(std::size_t n) {
  auto events = evalt::bench::make_events(n, evalt::bench::Layout::clustered);
  std::string text;
  char row[64];
  for (const auto& e : events) {
    const std::int64_t t = e.t + 1633953690975950;
    std::snprintf(row, sizeof row, "%lld.%06lld %d %d %d\n", static_cast<long long>(t / 1000000),
                  static_cast<long long>(t % 1000000), e.x, e.y, e.polarity);
    text += row;
  }
  return text;
}

void run(benchmark::State& state, const std::string& text, std::size_t n) {
  evalt::EventBuffer batch;
  std::int64_t seen = 0;
  for (auto _ : state) {
    // The in-memory source measures parsing, not the disk; the copy it consumes is made
    // outside the timing.
    state.PauseTiming();
    std::string copy = text;
    state.ResumeTiming();
    auto reader = evalt::CsvEventReader::from_text("bench", std::move(copy));
    seen = 0;
    while (reader.read(batch)) seen += static_cast<std::int64_t>(batch.size());
    benchmark::DoNotOptimize(batch.data());
  }
  if (seen != static_cast<std::int64_t>(n)) throw std::logic_error("reader lost events");
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(n));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(text.size()));
}

void BM_ParseCsv(benchmark::State& state) {
  const std::size_t n = 1'000'000;
  static const std::string text = make_csv(n);
  run(state, text, n);
}

void BM_ParseTxt(benchmark::State& state) {
  const std::size_t n = 1'000'000;
  static const std::string text = make_txt(n);
  run(state, text, n);
}

/// A file of a million events in the layout `ext` says, made once.
std::filesystem::path text_file(const std::string& ext) {
  const auto path = std::filesystem::temp_directory_path() / ("evalt_bench_events" + ext);
  if (!std::filesystem::exists(path)) {
    auto events = evalt::bench::make_events(1'000'000, evalt::bench::Layout::clustered);
    for (auto& e : events) e.t += 1633953690975950;
    evalt::CsvEventWriter writer(
        path, ext == ".txt" ? evalt::EventTextLayout::txt_seconds : evalt::EventTextLayout::csv_microseconds);
    writer.write(events);
    writer.close();
  }
  return path;
}

/// From a file through the chunked reader (page cache warm), at 1 and 2 io threads.
const bool file_benchmarks_registered = [] {
  evalt::bench::register_io_threads("BM_ReadTextFile/csv", [] { return text_file(".csv"); });
  evalt::bench::register_io_threads("BM_ReadTextFile/txt", [] { return text_file(".txt"); });
  for (const auto& p : evalt::bench::files_from_env("EVALT_BENCH_TEXT")) {
    evalt::bench::register_io_threads("BM_ReadTextFile/" + p.string(), [p] { return p; });
  }
  return true;
}();

/// Writing, for the simulator and `convert`.
void BM_WriteCsvFile(benchmark::State& state) {
  const std::size_t n = 1'000'000;
  const auto events = evalt::bench::make_events(n, evalt::bench::Layout::clustered);
  const auto path = std::filesystem::temp_directory_path() / "evalt_bench_out.csv";
  for (auto _ : state) {
    evalt::CsvEventWriter writer(path);
    writer.write(events);
    writer.close();
  }
  std::filesystem::remove(path);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(n));
}

}  // namespace

BENCHMARK(BM_ParseCsv)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ParseTxt)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteCsvFile)->Unit(benchmark::kMillisecond);
