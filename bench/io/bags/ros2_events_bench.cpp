// ROS 2 event decode speed: events per second through BagReader from an MCAP file of 10 M
// CDR dvs_msgs/msg/EventArray events (640x480 at 20 MEPS, messages of 1 ms: 20,000 events),
// chunks of about 640 KiB, uncompressed and zstd, from the page cache, one core.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>

#include "bench_events.hpp"
#include "evalt/io/bags/bag_reader.hpp"
#include "io/bags/bag_test_writer.hpp"
#include "io/bags/mcap_test_writer.hpp"
#include "read_every_event.hpp"

namespace {

namespace fs = std::filesystem;

constexpr std::size_t n_events = 10'000'000;
constexpr std::size_t per_message = 20'000;
constexpr std::size_t messages_per_chunk = 2;

const fs::path& mcap_for(const std::string& compression) {
  static std::map<std::string, fs::path> files;
  fs::path& p = files[compression];
  if (!p.empty()) return p;
  p = fs::temp_directory_path() /
      ("evalt_bench_events_" + (compression.empty() ? std::string("none") : compression) + ".mcap");
  const evalt::EventBuffer events = evalt::bench::make_events(n_events, evalt::bench::Layout::clustered);
  evalt::test_mcap::FileBuilder f;
  f.append(evalt::test_mcap::schema(1, "dvs_msgs/msg/EventArray", ""));
  f.append(evalt::test_mcap::channel(1, 1, "/dvs/events"));
  const std::int64_t epoch_us = 1'700'000'000'000'000;
  evalt::test_mcap::Bytes records;
  std::size_t in_chunk = 0, messages = 0;
  for (std::size_t first = 0; first < events.size(); first += per_message) {
    const std::size_t n = std::min(per_message, events.size() - first);
    evalt::test::PayloadWriter m = evalt::test::PayloadWriter::cdr_le();
    const std::int64_t t0 = epoch_us + events[first].t;
    m.header(static_cast<std::uint32_t>(t0 / 1'000'000), static_cast<std::uint32_t>(t0 % 1'000'000 * 1000), "dvs");
    m.u32(480).u32(640).u32(static_cast<std::uint32_t>(n));
    for (std::size_t i = first; i < first + n; ++i) {
      const std::int64_t t = epoch_us + events[i].t;
      m.u16(events[i].x).u16(events[i].y);
      m.i32(static_cast<std::int32_t>(t / 1'000'000)).u32(static_cast<std::uint32_t>(t % 1'000'000 * 1000));
      m.u8(events[i].polarity);
    }
    const evalt::test_mcap::Bytes r = evalt::test_mcap::message(1, static_cast<std::uint32_t>(messages),
                                                                static_cast<std::uint64_t>(t0) * 1000, m.bytes);
    records.insert(records.end(), r.begin(), r.end());
    ++messages;
    if (++in_chunk == messages_per_chunk || first + n == events.size()) {
      f.append_chunk(evalt::test_mcap::chunk(records, compression), {1}, compression);
      records.clear();
      in_chunk = 0;
    }
  }
  f.counts = {{1, messages}};
  f.messages = messages;
  evalt::test_mcap::write_file(p, f.finish(true));
  return p;
}

void BM_McapEventsDecode(benchmark::State& state, const std::string& compression) {
  evalt::bench::read_every_event<evalt::BagReader>(state, mcap_for(compression), n_events);
}

}  // namespace

BENCHMARK_CAPTURE(BM_McapEventsDecode, none, std::string(""))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_McapEventsDecode, zstd, std::string("zstd"))->Unit(benchmark::kMillisecond);
