// AEDAT 2.0 and 3.1 decode speed: events per second through JaerAedatReader, one core, from the
// page cache. 10 M events of a DAVIS346 at 20 Mev/s with IMU samples at 1 kHz; the 2.0 file also
// holds an APS sample per 50 events, which the reader skips.
#include "evalt/io/events/jaer_aedat.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <stdexcept>

#include "bench_events.hpp"
#include "io/events/jaer_aedat_writer.hpp"
#include "read_every_event.hpp"

namespace {

constexpr std::size_t n_events = 10'000'000;

const std::filesystem::path& file_for(evalt::JaerAedatVersion v) {
  static std::filesystem::path files[2];
  auto& p = files[v == evalt::JaerAedatVersion::v2_0 ? 0 : 1];
  if (p.empty()) {
    const auto events = evalt::bench::make_events(n_events, evalt::bench::Layout::clustered, 346, 260);
    p = std::filesystem::temp_directory_path() /
        (v == evalt::JaerAedatVersion::v2_0 ? "evalt_bench_jaer20.aedat" : "evalt_bench_jaer31.aedat");
    if (v == evalt::JaerAedatVersion::v2_0) {
      std::vector<evalt::test::Aedat2Imu> imu;
      for (std::int64_t t = 0; t < events.back().t; t += 1000) imu.push_back({t, {100, -200, 4096, 340, 5, -5, 1}});
      evalt::test::write_file(
          p, evalt::test::aedat2_file("eu.seebetter.ini.chips.davis.Davis346B", {346, 260}, events, imu, 50));
    } else {
      std::vector<evalt::ImuSample> imu;
      for (std::int64_t t = 0; t < events.back().t; t += 1000) imu.push_back({t, 0.01, -0.02, 0.0, 0.1, 0.2, 9.81});
      evalt::test::write_file(p, evalt::test::aedat31_file("DAVIS346B", events, imu, 4096));
    }
  }
  return p;
}

void BM_JaerAedatDecode(benchmark::State& state, evalt::JaerAedatVersion v) {
  const auto& path = file_for(v);
  evalt::bench::read_every_event<evalt::JaerAedatReader>(state, path, n_events);
}

}  // namespace

BENCHMARK_CAPTURE(BM_JaerAedatDecode, aedat20, evalt::JaerAedatVersion::v2_0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_JaerAedatDecode, aedat31, evalt::JaerAedatVersion::v3_1)->Unit(benchmark::kMillisecond);
