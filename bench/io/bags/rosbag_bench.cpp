// ROS 1 bag decode speed: events per second through BagReader, 10 M dvs_msgs/EventArray events
// (640x480 at 20 MEPS, messages of 1 ms: 20,000 events), in 768 KiB chunks as `rosbag record`
// writes them, uncompressed and lz4, from the page cache, one core.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>

#include "bench_events.hpp"
#include "evalt/io/bags/bag_reader.hpp"
#include "io/bags/bag_test_writer.hpp"
#include "read_every_event.hpp"

namespace {

constexpr std::size_t n_events = 10'000'000;
constexpr std::size_t per_message = 20'000;
constexpr std::size_t chunk_bytes = 768 * 1024;

const std::filesystem::path& bag_for(const std::string& compression) {
  static std::map<std::string, std::filesystem::path> files;
  auto& p = files[compression];
  if (!p.empty()) return p;
  p = std::filesystem::temp_directory_path() / ("evalt_bench_" + compression + ".bag");
  const evalt::EventBuffer events = evalt::bench::make_events(n_events, evalt::bench::Layout::clustered);
  evalt::test::Ros1BagWriter w;
  w.compression = compression;
  w.connections = {{0, "/dvs/events", "dvs_msgs/EventArray", "5e8beee5a6c107e504c2e78903c224b8", ""}};
  std::size_t in_chunk = chunk_bytes;
  const std::int64_t epoch_us = 1'700'000'000'000'000;
  for (std::size_t first = 0; first < events.size(); first += per_message) {
    const std::size_t n = std::min(per_message, events.size() - first);
    evalt::test::PayloadWriter m = evalt::test::PayloadWriter::ros1();
    const std::int64_t t0 = epoch_us + events[first].t;
    m.header(static_cast<std::uint32_t>(t0 / 1'000'000), static_cast<std::uint32_t>(t0 % 1'000'000 * 1000), "dvs");
    m.u32(480).u32(640).u32(static_cast<std::uint32_t>(n));
    for (std::size_t i = first; i < first + n; ++i) {
      const std::int64_t t = epoch_us + events[i].t;
      m.u16(events[i].x)
          .u16(events[i].y)
          .time(static_cast<std::uint32_t>(t / 1'000'000), static_cast<std::uint32_t>(t % 1'000'000 * 1000));
      m.u8(events[i].polarity);
    }
    if (in_chunk + m.bytes.size() > chunk_bytes) w.chunks.emplace_back(), in_chunk = 0;
    in_chunk += m.bytes.size();
    w.chunks.back().push_back({0, static_cast<std::uint64_t>(t0) * 1000, std::move(m.bytes)});
  }
  evalt::test::write_file(p, w.bytes());
  return p;
}

void BM_RosbagDecode(benchmark::State& state, const std::string& compression) {
  evalt::bench::read_every_event<evalt::BagReader>(state, bag_for(compression), n_events);
}

}  // namespace

BENCHMARK_CAPTURE(BM_RosbagDecode, none, std::string("none"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RosbagDecode, lz4, std::string("lz4"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RosbagDecode, bz2, std::string("bz2"))->Unit(benchmark::kMillisecond)->Iterations(1);
