// Prophesee decode speed: events per second through PropheseeRawReader (EVT 2.0, 2.1, 3.0)
// and PropheseeDatReader from the page cache, and Evt3Decoder from memory, one core.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <span>
#include <stdexcept>
#include <string>

#include "evalt/io/events/evt3_decoder.hpp"
#include "evalt/io/events/prophesee_dat.hpp"
#include "evalt/io/events/prophesee_raw.hpp"
#include "io/events/prophesee_test_writer.hpp"
#include "read_every_event.hpp"

namespace {

namespace tp = evalt::test::prophesee;

constexpr std::size_t n_events = 5'000'000;

// Bursts of up to 12 pixels along 1-3 rows every ~1 us on 640x480 (~10 M events/s): the
// vectors of EVT 2.1 and 3.0 fill as they do on a moving scene.
const evalt::EventBuffer& events() {
  static const evalt::EventBuffer e = tp::random_events(n_events, 640, 480, 0, 1, 42);
  return e;
}

const std::filesystem::path& file_for(const std::string& kind) {
  static std::map<std::string, std::filesystem::path> files;
  auto& p = files[kind];
  if (p.empty()) {
    p = std::filesystem::temp_directory_path() / ("evalt_bench_prophesee_" + kind);
    std::string bytes;
    if (kind == "evt2") bytes = tp::raw_header("2.0", "EVT2", 640, 480) + tp::encode_evt2(events());
    if (kind == "evt21") bytes = tp::raw_header("2.1", "EVT21", 640, 480) + tp::encode_evt21(events());
    if (kind == "evt3") bytes = tp::raw_header("3.0", "EVT3", 640, 480) + tp::encode_evt3(events());
    if (kind == "dat") bytes = tp::encode_dat(events(), 640, 480);
    std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  return p;
}

template <class Reader>
void BM_ReadFile(benchmark::State& state, const std::string& kind) {
  const auto& path = file_for(kind);
  evalt::bench::read_every_event<Reader>(state, path, events().size());
  state.counters["bytes_per_event"] =
      static_cast<double>(std::filesystem::file_size(path)) / static_cast<double>(events().size());
}

// The decoder alone, as the ROS 2 bag reader will use it: 64 KiB payloads into one buffer.
void BM_Evt3DecoderMemory(benchmark::State& state) {
  const std::string words = tp::encode_evt3(events());
  const std::span<const std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(words.data()), words.size());
  evalt::EventBuffer out;
  evalt::Evt3Decoder decoder("bench", {{640, 480}, 1000});
  for (auto _ : state) {
    decoder.reset();
    for (std::size_t i = 0; i < bytes.size(); i += 65536) {
      out.clear();
      decoder.decode(bytes.subspan(i, std::min<std::size_t>(65536, bytes.size() - i)), out);
    }
    benchmark::DoNotOptimize(out.data());
  }
  if (decoder.counts().events != static_cast<std::int64_t>(events().size())) throw std::logic_error("lost events");
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * decoder.counts().events);
}

}  // namespace

void BM_RawFile(benchmark::State& state, const std::string& kind) {
  BM_ReadFile<evalt::PropheseeRawReader>(state, kind);
}
void BM_DatFile(benchmark::State& state) { BM_ReadFile<evalt::PropheseeDatReader>(state, "dat"); }

BENCHMARK_CAPTURE(BM_RawFile, evt2, std::string("evt2"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RawFile, evt21, std::string("evt21"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RawFile, evt3, std::string("evt3"))->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DatFile)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Evt3DecoderMemory)->Unit(benchmark::kMillisecond);
