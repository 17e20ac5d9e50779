// `evalt convert IN OUT`: events between AEDAT4, CSV and TXT; a PX4 ULog into sensor CSVs.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "commands.hpp"
#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/io/events/event_file.hpp"
#include "evalt/io/flights/sample_csv.hpp"
#include "evalt/io/logs/ulog_flight.hpp"
#include "ulog_options.hpp"

namespace evalt::app {

namespace {

struct ConvertOptions {
  std::string in, out;
  EventFileConversion conversion;
  int width = 0, height = 0;
  UlogOptions ulog;
};

void convert_ulog(const ConvertOptions& o, const CLI::App& cli) {
  const UlogMapping mapping = ulog_mapping(o.ulog, cli);
  namespace fs = std::filesystem;
  const fs::path dir = o.out;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw InputError(o.out, "exists and is not a folder");
  if (fs::is_directory(dir, ec)) {
    const std::vector<fs::path> outputs{dir / "imu.csv", dir / "telemetry.csv", dir / "rtk.csv"};
    check_outputs(outputs, std::vector<fs::path>{o.in});
  } else {
    check_output_path(dir);  // a new folder where one can be made
  }
  const UlogFlight flight = read_ulog_flight(o.in, mapping);
  if (flight.logs.telemetry.empty()) {
    throw InputError(o.in,
                     "no telemetry: no '" + mapping.attitude_topic + "' sample lies within the airspeed's samples");
  }
  fs::create_directories(dir, ec);
  if (ec) throw InputError(o.out, "cannot create the folder: " + ec.message());
  write_imu_csv(dir / "imu.csv", flight.logs.imu);
  write_telemetry_csv(dir / "telemetry.csv", flight.logs.telemetry);
  bool removed_truth = false;
  if (!flight.logs.truth.empty()) {
    write_ground_truth_csv(dir / "rtk.csv", flight.logs.truth);
  } else if (fs::is_regular_file(dir / "rtk.csv", ec)) {
    // Another flight's truth must not stay beside this flight's logs.
    removed_truth = fs::remove(dir / "rtk.csv", ec);
  }
  std::printf(
      "%s: %zu IMU, %zu telemetry and %zu ground-truth samples (truth: %s; %lld of %lld GPS samples with an "
      "RTK fix)\n",
      o.out.c_str(), flight.logs.imu.size(), flight.logs.telemetry.size(), flight.logs.truth.size(),
      std::string(to_string(flight.truth_source)).c_str(), static_cast<long long>(flight.rtk_samples),
      static_cast<long long>(flight.gps_samples));
  if (removed_truth) std::printf("%s: removed the rtk.csv that was there (this log gives no truth)\n", o.out.c_str());
  for (const std::string& w : ulog_warnings(flight)) warn(o.in, w);
}

}  // namespace

Command add_convert_command(CLI::App& app) {
  using Options = ConvertOptions;
  auto o = std::make_shared<Options>();
  CLI::App* cli =
      app.add_subcommand("convert",
                         "Convert events between AEDAT4, CSV and TXT (by the output's extension), or a PX4 ULog "
                         "(.ulg) into a flight folder's imu.csv, telemetry.csv and rtk.csv");
  cli->add_option("IN", o->in, "input event file (.aedat4, .csv or .txt) or PX4 log (.ulg)")->required();
  cli->add_option("OUT", o->out, "output event file (.aedat4, .csv or .txt); for a ULog, a folder")->required();
  cli->add_option("--compression", o->conversion.compression, "AEDAT4 output: none, lz4, lz4-high, zstd, zstd-high")
      ->capture_default_str();
  cli->add_flag("--salvage", o->conversion.salvage,
                "AEDAT4 input: convert what is whole of a truncated or damaged file (a warning says how much)");
  cli->add_option("--width", o->width, "sensor width for AEDAT4 output from text input");
  cli->add_option("--height", o->height, "sensor height for AEDAT4 output from text input");
  add_ulog_options(*cli, o->ulog);
  cli->footer(
      "Examples:\n  evalt convert dv.aedat4 events.csv\n"
      "  evalt convert events.txt events.aedat4 --width 346 --height 260 --compression zstd\n"
      "  evalt convert log.ulg flight/ --truth rtk\n");
  return {cli, [o, cli] {
            if (is_ulog_path(o->in)) {
              convert_ulog(*o, *cli);
              return;
            }
            ulog_mapping(o->ulog, *cli, false);  // a ULog option on events would be ignored
            const bool width = cli->count("--width") > 0, height = cli->count("--height") > 0;
            if (width != height) throw ConfigError("give both --width and --height, or neither");
            if (width) {
              check_range("--width", o->width, 1, 65535);
              check_range("--height", o->height, 1, 65535);
              o->conversion.resolution = cv::Size(o->width, o->height);
            }
            std::string salvaged;  // told once the conversion has succeeded
            EventFileConversion conversion = o->conversion;
            conversion.on_salvaged = [&salvaged](const std::string& summary) { salvaged = summary; };
            check_outputs(std::vector<std::filesystem::path>{o->out}, std::vector<std::filesystem::path>{o->in});
            convert_event_file(o->in, o->out, conversion);
            if (!salvaged.empty()) warn(o->in, salvaged);
          }};
}

}  // namespace evalt::app
