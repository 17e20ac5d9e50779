// `evalt bench`: throughput, the highest event rate at which every slice is processed in
// real time (see evalt/evaluation/throughput.hpp).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "evalt/core/atomic_file.hpp"
#include "evalt/evaluation/memory_bandwidth.hpp"
#include "evalt/evaluation/throughput.hpp"
#include "evalt/io/flights/flight_folder.hpp"
#include "evalt/sim/flight_simulator.hpp"
#include "shedding_option.hpp"

namespace evalt::app {

Command add_bench_command(CLI::App& app) {
  struct Options {
    std::string json, flight, config, max_events;
    ThroughputPlan plan;
  };
  auto o = std::make_shared<Options>();
  o->plan.threads.clear();  // empty: 1 and all
  CLI::App* cli =
      app.add_subcommand("bench", "Throughput: the highest event rate at which every slice is processed in real time");
  cli->add_option("--json", o->json, "write the results as JSON");
  cli->add_option("--flight", o->flight, "replay this flight folder (default: a simulated cruise)");
  cli->add_option("--config", o->config, "pipeline config YAML to measure (default: the thesis' values)");
  cli->add_option("--rates", o->plan.rates_meps, "event rates to measure, MEPS")->delimiter(',');
  cli->add_option("--windows", o->plan.windows_ms, "window lengths, ms")->delimiter(',');
  cli->add_option("--threads", o->plan.threads, "thread counts (default: 1 and all)")->delimiter(',');
  cli->add_option("--slices", o->plan.slices, "slices timed per case")->capture_default_str();
  cli->add_option("--max-rate", o->plan.max_rate_meps, "upper end of the search for the real-time limit, MEPS")
      ->capture_default_str();
  cli->add_option("--core-speed", o->plan.core_speed,
                  "a stand-in for a slower core: its speed as a fraction of this one's (0.05..1; times are divided "
                  "by it, and auto shedding aims at that share of the window)")
      ->capture_default_str();
  add_shedding_option(*cli, o->max_events);
  cli->footer(
      "Examples:\n  evalt bench\n  evalt bench --flight flight/ --threads 1,4 --json bench.json\n"
      "  evalt bench --rates 1,5,10 --windows 10,20 --slices 200 --config config.yaml\n"
      "  evalt bench --windows 10 --threads 1 --rates 500,1000,2000 --max-events-per-slice 1000000\n");
  return {
      cli, [o] {
        for (const double r : o->plan.rates_meps) check_range("--rates", r, 1e-3, 1e5);
        for (const double w : o->plan.windows_ms) check_range("--windows", w, 1, 1e4);
        for (const int n : o->plan.threads) check_range("--threads", n, 1, 64);
        check_range("--slices", o->plan.slices, 1, 1e5);
        check_range("--max-rate", o->plan.max_rate_meps, 1, 1e5);
        check_range("--core-speed", o->plan.core_speed, 0.05, 1);
        if (!o->config.empty()) o->plan.pipeline = read_pipeline_config(o->config);  // its slicing, threads: the plan's
        apply_shedding_option(o->plan.pipeline, o->max_events);  // before the replay is simulated
        const std::vector<std::filesystem::path> json{o->json};
        std::vector<std::filesystem::path> inputs =
            o->flight.empty() ? std::vector<std::filesystem::path>{} : flight_inputs({}, o->flight);
        if (!o->config.empty()) inputs.emplace_back(o->config);
        check_outputs(json, inputs);
        ReplayFlight replay;
        if (!o->flight.empty()) {
          RecordedFlight flight = read_flight_folder(o->flight);
          replay = make_replay(flight.camera, *flight.events, flight.read_logs());
        } else {
          std::fprintf(stderr, "bench: simulating 0.6 s of cruise at 640x480 to replay...\n");
          sim::FlightSimulatorConfig cruise;
          cruise.scenario = sim::Scenario::cruise;
          cruise.duration_s = 0.6;
          sim::FlightSimulator simulator(cruise);
          replay = make_replay(simulator.camera(), simulator, simulator.logs());
        }
        ThroughputPlan plan = o->plan;
        if (plan.threads.empty()) {
          plan.threads.push_back(1);
          const int all = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
          if (all > 1) plan.threads.push_back(all);
        }
        for (const int n : plan.threads) {
          const MemoryReadRate m = measure_memory_read(n);
          std::printf("memory read, %d thread%s: %.1f GB/s, %.0f M events/s of %zu bytes\n", n, n > 1 ? "s" : "",
                      m.bytes_per_s * 1e-9, m.meps(), sizeof(Event));
        }
        std::printf("%9s %7s %8s %9s %9s %9s %8s | %7s %7s %7s %7s %7s %6s\n", "window_ms", "threads", "MEPS",
                    "mean_ms", "p99_ms", "slack_ms", "realtime", "accum", "detect", "pyramid", "track", "corners",
                    "binned");
        const ThroughputResults results = run_throughput_plan(
            replay, plan,
            [](const ThroughputCase& c) {
              std::printf("%9.0f %7d %8.0f %9.2f %9.2f %9.2f %7.0f%% | %7.2f %7.2f %7.2f %7.2f %7.0f %5.0f%%\n",
                          static_cast<double>(c.window_us) * 1e-3, c.threads, c.meps, c.mean_ms, c.p99_ms, c.slack_ms,
                          100 * c.realtime_fraction, c.accumulate_ms, c.detect_ms, c.pyramid_ms, c.track_ms,
                          c.corner_budget, 100 * c.binned);
            },
            [](const RealtimeLimit& l) {
              std::printf("   -> %g ms, %d thread%s: every slice in real time up to %.0f MEPS\n", l.window_ms,
                          l.threads, l.threads > 1 ? "s" : "", l.max_realtime_meps);
            });
        if (!o->json.empty()) {
          AtomicOutputFile f(o->json);
          f.write(throughput_json(results));
          f.commit();
        }
      }};
}

}  // namespace evalt::app
