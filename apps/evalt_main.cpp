// The evalt command line: a thin user of the library. Exit codes (contract): 0 success,
// 2 bad input or usage (one line on stderr), 1 internal error.

#include <algorithm>
#include <cstdio>
#include <unistd.h>
#include <optional>
#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <opencv2/core/utils/logger.hpp>

#include "evalt/core/error.hpp"
#include "evalt/io/aedat4.hpp"
#include "evalt/io/csv_event_writer.hpp"
#include "evalt/io/event_file.hpp"
#include "evalt/io/event_file_info.hpp"
#include "evalt/sim/flight_simulator.hpp"
#include "bench_command.hpp"
#include "run_command.hpp"

namespace {

constexpr int exit_bad_input = 2;
constexpr int exit_internal = 1;

std::string json_escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char code[8];
      std::snprintf(code, sizeof code, "\\u%04x", static_cast<unsigned>(c));
      out += code;
    } else {
      out += c;
    }
  }
  return out;
}

/// The contract promises one line per error: control characters from file contents must not
/// break it.
std::string one_line(std::string text) {
  for (char& c : text) {
    if (static_cast<unsigned char>(c) < 0x20) c = ' ';
  }
  return text;
}

void print_info(const std::string& file, const evalt::EventFileInfo& info, bool json) {
  const auto ll = [](std::int64_t v) { return static_cast<long long>(v); };
  if (json) {
    std::printf("{\"file\": \"%s\", \"format\": \"%s\", \"compression\": \"%s\", \"data_table\": %s, \"packets\": %lld, "
                "\"width\": %d, \"height\": %d, \"resolution_declared\": %s, \"events\": %lld, \"on_events\": %lld, "
                "\"first_t_us\": %lld, \"last_t_us\": %lld, \"duration_s\": %.6f, \"mean_meps\": %.6f, "
                "\"imu_samples\": %lld, \"streams\": [",
                json_escape(file).c_str(), info.format.c_str(), info.compression.c_str(), info.data_table ? "true" : "false",
                ll(info.packets), info.resolution.width, info.resolution.height,
                info.resolution_declared ? "true" : "false", ll(info.event_count), ll(info.on_count), ll(info.first_t),
                ll(info.last_t), info.duration_s(), info.mean_meps(), ll(info.imu_samples));
    for (std::size_t i = 0; i < info.streams.size(); ++i) {
      const auto& s = info.streams[i];
      std::printf("%s{\"id\": %d, \"name\": \"%s\", \"type\": \"%s\", \"width\": %d, \"height\": %d, \"packets\": %lld, "
                  "\"elements\": %lld}",
                  i ? ", " : "", s.id, json_escape(s.name).c_str(), json_escape(s.type).c_str(), s.resolution.width,
                  s.resolution.height, ll(s.packets), ll(s.elements));
    }
    std::printf("]}\n");
    return;
  }
  std::printf("file:        %s\n", file.c_str());
  std::printf("format:      %s, compression %s\n", info.format.c_str(), info.compression.c_str());
  if (info.format == "aedat4") {
    std::printf("packets:     %lld (%s)\n", ll(info.packets), info.data_table ? "from the file data table" : "no data table: scanned");
    for (const auto& s : info.streams) {
      std::printf("stream %d:    %s (%s)", s.id, s.name.c_str(), s.type.c_str());
      if (s.resolution.width > 0) std::printf(" %dx%d", s.resolution.width, s.resolution.height);
      std::printf(", %lld packets", ll(s.packets));
      if (s.elements >= 0) std::printf(", %lld elements", ll(s.elements));
      std::printf("\n");
    }
  } else {
    std::printf("stream:      events\n");
  }
  std::printf("resolution:  %dx%d (%s)\n", info.resolution.width, info.resolution.height,
              info.resolution_declared ? "declared" : "bounding box of events");
  if (info.on_count >= 0) {
    std::printf("events:      %lld (%lld ON)\n", ll(info.event_count), ll(info.on_count));
  } else {
    std::printf("events:      %lld\n", ll(info.event_count));
  }
  if (info.event_count > 0) {
    std::printf("time:        %lld .. %lld us (%.6f s)\n", ll(info.first_t), ll(info.last_t), info.duration_s());
    std::printf("mean rate:   %.3f MEPS\n", info.mean_meps());
  }
  if (info.format == "aedat4") std::printf("imu samples: %lld\n", ll(info.imu_samples));
}

/// `evalt convert IN OUT`: AEDAT4 <-> CSV events, streaming. AEDAT4 output needs the sensor
/// size: given, declared by the input, or found by a first pass over it.
void convert(const std::string& in, const std::string& out, const std::string& compression, int width, int height) {
  std::optional<cv::Size> declared;
  if (width > 0 && height > 0) declared = cv::Size(width, height);
  evalt::EventBuffer batch;
  if (evalt::is_aedat4_path(out)) {
    cv::Size size = declared.value_or(cv::Size(0, 0));
    if (size.width == 0) {
      evalt::EventFileReader probe(in);
      size = probe.resolution();
      if (size.width == 0) {
        int mx = 0, my = 0;
        while (probe.read(batch)) {
          for (const auto& e : batch) {
            mx = std::max<int>(mx, e.x);
            my = std::max<int>(my, e.y);
          }
        }
        size = {mx + 1, my + 1};
      }
    }
    evalt::EventFileReader reader(in, declared);
    evalt::Aedat4Writer writer(out, {.compression = evalt::parse_aedat4_compression(compression), .resolution = size});
    while (reader.read(batch)) writer.write_events(batch);
    const auto imu = reader.imu();
    writer.write_imu(imu);
    writer.close();
    return;
  }
  evalt::EventFileReader reader(in, declared);
  evalt::CsvEventWriter writer(out);
  while (reader.read(batch)) writer.write(batch);
  writer.close();
}

}  // namespace

int main(int argc, char** argv) {
  // Errors reach the user as one line of ours; OpenCV's own warnings would add lines to stderr.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  CLI::App app{"evalt: altitude above ground from an event camera's optical flow"};
  app.set_version_flag("--version", "evalt 0.1.0");
  app.require_subcommand(0, 1);

  auto* info_cmd = app.add_subcommand("info", "Describe an event file (AEDAT4, CSV or TXT events)");
  std::string info_file;
  bool info_json = false;
  info_cmd->add_option("FILE", info_file, "event file")->required();
  info_cmd->add_flag("--json", info_json, "machine-readable output");
  bool info_decode = false;
  info_cmd->add_flag("--decode", info_decode, "AEDAT4: decode and check every event packet instead of trusting the data table");

  auto* convert_cmd = app.add_subcommand("convert", "Convert events between AEDAT4 and CSV (by the output's extension)");
  std::string convert_in, convert_out, convert_compression = "lz4";
  int convert_width = 0, convert_height = 0;
  convert_cmd->add_option("IN", convert_in, "input event file (.aedat4, .csv or .txt)")->required();
  convert_cmd->add_option("OUT", convert_out, "output event file (.aedat4 or .csv)")->required();
  convert_cmd->add_option("--compression", convert_compression, "AEDAT4 output: none, lz4, lz4-high, zstd, zstd-high")
      ->capture_default_str();
  convert_cmd->add_option("--width", convert_width, "sensor width for AEDAT4 output from text input");
  convert_cmd->add_option("--height", convert_height, "sensor height for AEDAT4 output from text input");

  auto* sim_cmd = app.add_subcommand("simulate", "Simulate an event-camera flight with ground truth into a flight folder");
  evalt::sim::FlightSimulatorConfig sim;
  std::string sim_out, sim_scenario = "mission", sim_sensitivity = "medium", sim_format = "aedat4", sim_texture;
  int sim_width = 640, sim_height = 480;
  unsigned long long sim_seed = 1;
  sim_cmd->add_option("--out", sim_out, "flight folder to write")->required();
  sim_cmd->add_option("--scenario", sim_scenario, "mission, cruise, turn, landing or rotation")->capture_default_str();
  sim_cmd->add_option("--duration", sim.duration_s, "seconds (default: the scenario's length)");
  sim_cmd->add_option("--seed", sim_seed, "random seed")->capture_default_str();
  sim_cmd->add_option("--width", sim_width, "sensor width, pixels")->capture_default_str();
  sim_cmd->add_option("--height", sim_height, "sensor height, pixels")->capture_default_str();
  sim_cmd->add_option("--efps", sim.efps, "readout frames per second (100..15000; 0: continuous)")->capture_default_str();
  sim_cmd->add_option("--sensitivity", sim_sensitivity, "very-low, low, medium, high, very-high")->capture_default_str();
  sim_cmd->add_option("--lux", sim.lux, "scene illumination (low light: ~50)")->capture_default_str();
  sim_cmd->add_option("--texture", sim_texture, "ground texture image (tiled, mirrored)");
  sim_cmd->add_option("--texture-scale", sim.texture_metres_per_pixel, "metres per texture pixel")->capture_default_str();
  sim_cmd->add_option("--buildings", sim.buildings, "box buildings beside the path")->capture_default_str();
  sim_cmd->add_option("--format", sim_format, "events file: aedat4 or csv")->capture_default_str();

  auto* run_cmd = app.add_subcommand("run", "Estimate altitude over a recorded flight and compare it with ground truth");
  evalt::app::RunOptions run;
  run_cmd->add_option("--flight", run.flight, "flight folder (events.aedat4|csv|txt, imu.csv, telemetry.csv, rtk.csv, camera.yaml)");
  run_cmd->add_option("--events", run.events, "event file (AEDAT4, CSV or TXT)");
  run_cmd->add_option("--imu", run.imu, "IMU CSV (default: the AEDAT4 file's imu stream)");
  run_cmd->add_option("--telemetry", run.telemetry, "telemetry CSV");
  run_cmd->add_option("--rtk", run.rtk, "ground truth CSV");
  run_cmd->add_option("--camera", run.camera, "camera YAML");
  run_cmd->add_option("--config", run.config, "pipeline config YAML (default: the thesis' values)");
  run_cmd->add_option("--out", run.out, "trace CSV to write");
  run_cmd->add_option("--report", run.report, "report JSON to write");
  run_cmd->add_option("--plot", run.plot, "altitude plot PNG to write");
  run_cmd->add_option("--video", run.video, "folder for one PNG per slice: edge image and flow vectors");
  run_cmd->add_option("--threads", run.threads, "threads (1: sequential; 2: accumulation beside flow; 3+: also FAST beside LK; 0: as the config says)")->capture_default_str();
  run_cmd->add_option("--time-offset-us", run.time_offset_us, "added to the IMU, telemetry and RTK timestamps")->capture_default_str();
  run_cmd->add_option("--min-gt", run.min_gt_m, "errors only where the truth is at least this, metres")->capture_default_str();

  auto* eval_cmd = app.add_subcommand("eval", "Error of an altitude trace against ground truth");
  evalt::app::EvalOptions ev;
  eval_cmd->add_option("--trace", ev.trace, "trace CSV from evalt run")->required();
  eval_cmd->add_option("--rtk", ev.rtk, "ground truth CSV")->required();
  eval_cmd->add_option("--report", ev.report, "report JSON to write");
  eval_cmd->add_option("--min-gt", ev.min_gt_m, "errors only where the truth is at least this, metres")->capture_default_str();
  eval_cmd->add_option("--time-offset-us", ev.time_offset_us, "added to the RTK timestamps")->capture_default_str();

  auto* bench_cmd = app.add_subcommand("bench", "Throughput: the highest event rate at which every slice is processed in real time");
  evalt::app::BenchOptions bench;
  bench_cmd->add_option("--json", bench.json, "write the results as JSON");
  bench_cmd->add_option("--flight", bench.flight, "replay this flight folder (default: a simulated cruise)");
  bench_cmd->add_option("--rates", bench.rates, "event rates to measure, MEPS")->delimiter(',');
  bench_cmd->add_option("--windows", bench.windows_ms, "window lengths, ms")->delimiter(',');
  bench_cmd->add_option("--threads", bench.threads, "thread counts (default: 1 and all)")->delimiter(',');
  bench_cmd->add_option("--slices", bench.slices, "slices timed per case")->capture_default_str();
  bench_cmd->add_option("--max-rate", bench.max_rate, "upper end of the search for the real-time limit, MEPS")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "evalt: " << e.what() << " (see evalt --help)\n";
    return exit_bad_input;
  }

  try {
    if (*info_cmd) {
      print_info(info_file, evalt::describe_event_file(info_file, info_decode), info_json);
      return 0;
    }
    if (*bench_cmd) {
      evalt::app::bench(bench);
      return 0;
    }
    if (*run_cmd) {
      evalt::app::run(run);
      return 0;
    }
    if (*eval_cmd) {
      evalt::app::eval(ev);
      return 0;
    }
    if (*sim_cmd) {
      sim.scenario = evalt::sim::parse_scenario(sim_scenario);
      sim.sensitivity = evalt::sim::parse_sensitivity(sim_sensitivity);
      sim.resolution = {sim_width, sim_height};
      sim.seed = sim_seed;
      if (!sim_texture.empty()) sim.texture = sim_texture;
      if (sim_format != "aedat4" && sim_format != "csv") throw evalt::ConfigError("--format must be aedat4 or csv, got '" + sim_format + "'");
      sim.aedat4 = sim_format == "aedat4";
      if (sim.efps != 0 && (sim.efps < 100 || sim.efps > 15000)) throw evalt::ConfigError("--efps must be 100..15000 (or 0)");
      const bool tty = isatty(fileno(stderr)) != 0;
      const auto summary = evalt::sim::simulate_flight(sim, sim_out, [&](double f) {
        if (tty) std::fprintf(stderr, "\rsimulating %s: %5.1f %%", sim_scenario.c_str(), 100 * f);
      });
      if (tty) std::fprintf(stderr, "\n");
      std::printf("simulated %s: %.1f s of flight, %lld events (%.2f MEPS mean), %lld rendered images, %.1f s wall "
                  "(%.2f simulated s per wall s) into %s\n",
                  sim_scenario.c_str(), summary.simulated_s, static_cast<long long>(summary.events),
                  summary.events / summary.simulated_s * 1e-6, static_cast<long long>(summary.steps), summary.wall_s,
                  summary.simulated_s / summary.wall_s, sim_out.c_str());
      return 0;
    }
    if (*convert_cmd) {
      convert(convert_in, convert_out, convert_compression, convert_width, convert_height);
      return 0;
    }
    std::cout << app.help();
    return 0;
  } catch (const evalt::Error& e) {
    std::cerr << "evalt: " << one_line(e.what()) << '\n';
    return exit_bad_input;
  } catch (const std::exception& e) {
    std::cerr << "evalt: internal error: " << one_line(e.what()) << '\n';
    return exit_internal;
  }
}
