#include "bench_command.hpp"

#include <cstdio>
#include <filesystem>
#include <random>
#include <thread>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/io/event_file.hpp"
#include "evalt/io/sample_csv.hpp"
#include "evalt/pipeline/throughput.hpp"
#include "evalt/sim/flight_simulator.hpp"

namespace evalt::app {
namespace fs = std::filesystem;

namespace {

ReplayFlight load(const fs::path& dir) {
  ReplayFlight f;
  f.camera = read_camera_yaml(dir / "camera.yaml");
  fs::path events;
  for (const char* name : {"events.aedat4", "events.csv", "events.txt"}) {
    if (fs::exists(dir / name)) {
      events = dir / name;
      break;
    }
  }
  if (events.empty()) throw InputError(dir.string(), "flight folder has no events file");
  EventFileReader reader(events, f.camera.resolution);
  EventBuffer batch;
  // A second of flight is plenty to replay; more would only take memory.
  while (reader.read(batch)) {
    f.events.insert(f.events.end(), batch.begin(), batch.end());
    if (f.events.back().t - f.events.front().t > 1'000'000) break;
  }
  f.imu = fs::exists(dir / "imu.csv") ? read_imu_csv(dir / "imu.csv") : reader.imu();
  f.telemetry = read_telemetry_csv(dir / "telemetry.csv");
  return f;
}

}  // namespace

void bench(const BenchOptions& o) {
  ReplayFlight flight;
  if (!o.flight.empty()) {
    flight = load(o.flight);
  } else {
    // The default stream: 0.6 s of the simulated cruise at 640x480, made on the spot.
    const fs::path dir = fs::temp_directory_path() / ("evalt-bench-" + std::to_string(std::random_device{}()));
    sim::FlightSimulatorConfig c;
    c.scenario = sim::Scenario::cruise;
    c.duration_s = 0.6;
    std::fprintf(stderr, "bench: simulating 0.6 s of cruise at 640x480 to replay...\n");
    sim::simulate_flight(c, dir);
    flight = load(dir);
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::vector<int> threads = o.threads;
  if (threads.empty()) {
    threads.push_back(1);
    const int all = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    if (all > 1) threads.push_back(all);
  }
  const PipelineConfig base;
  std::string cases = "[", maxima = "[";
  std::printf("%9s %7s %8s %9s %9s %9s %8s | %7s %7s %7s %7s\n", "window_ms", "threads", "MEPS", "mean_ms", "p99_ms",
              "slack_ms", "realtime", "accum", "detect", "pyramid", "track");
  for (const double w : o.windows_ms) {
    const auto window_us = static_cast<std::int64_t>(w * 1000);
    for (const int n : threads) {
      for (const double r : o.rates) {
        const ThroughputCase c = measure_throughput(flight, base, r, window_us, n, o.slices);
        std::printf("%9.0f %7d %8.0f %9.2f %9.2f %9.2f %7.0f%% | %7.2f %7.2f %7.2f %7.2f\n", w, n, r, c.mean_ms, c.p99_ms,
                    c.slack_ms, 100 * c.realtime_fraction, c.accumulate_ms, c.detect_ms, c.pyramid_ms, c.track_ms);
        char buf[512];
        std::snprintf(buf, sizeof buf,
                      "%s{\"window_ms\": %g, \"threads\": %d, \"meps\": %g, \"mean_ms\": %.3f, \"p99_ms\": %.3f, "
                      "\"slack_ms\": %.3f, \"realtime_fraction\": %.3f, \"accumulate_ms\": %.3f, \"detect_ms\": %.3f, "
                      "\"pyramid_ms\": %.3f, \"track_ms\": %.3f, \"derotate_ms\": %.3f, \"estimate_ms\": %.3f}",
                      cases.size() > 1 ? ", " : "", w, n, r, c.mean_ms, c.p99_ms, c.slack_ms, c.realtime_fraction,
                      c.accumulate_ms, c.detect_ms, c.pyramid_ms, c.track_ms, c.derotate_ms, c.estimate_ms);
        cases += buf;
      }
      const double best = max_realtime_meps(flight, base, window_us, n, 1, o.max_rate, o.slices);
      std::printf("   -> %g ms, %d thread%s: every slice in real time up to %.0f MEPS\n", w, n, n > 1 ? "s" : "", best);
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s{\"window_ms\": %g, \"threads\": %d, \"max_realtime_meps\": %.1f}",
                    maxima.size() > 1 ? ", " : "", w, n, best);
      maxima += buf;
    }
  }
  if (!o.json.empty()) {
    AtomicOutputFile f(o.json);
    f.write("{\"cases\": " + cases + "],\n \"max_realtime\": " + maxima + "]}\n");
    f.commit();
  }
}

}  // namespace evalt::app
