// `evalt convert IN OUT`: a recording's events to AEDAT4, CSV or TXT, or it into a flight folder;
// a PX4 ULog into sensor CSVs.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "commands.hpp"
#include "convert_folders.hpp"
#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/io/datasets/dataset.hpp"
#include "evalt/io/events/event_file.hpp"
#include "evalt/io/logs/ulog_flight.hpp"

namespace evalt::app {

Command add_convert_command(CLI::App& app) {
  using Options = ConvertOptions;
  auto o = std::make_shared<Options>();
  CLI::App* cli =
      app.add_subcommand("convert",
                         "Convert a recording's events to AEDAT4, CSV or TXT (by the output's extension), a recording "
                         "into a folder, or a PX4 ULog (.ulg) into a flight folder's imu.csv, telemetry.csv and rtk.csv");
  cli->add_option("IN", o->in, "event recording (any format evalt reads), dataset folder, or PX4 log (.ulg)")->required();
  cli->add_option("OUT", o->out,
                  "event file (.aedat4, .csv or .txt), or a folder (a name without extension, or ending in /)")
      ->required();
  cli->add_option("--compression", o->conversion.compression, "AEDAT4 output: none, lz4, lz4-high, zstd, zstd-high")
      ->capture_default_str();
  cli->add_flag("--salvage", o->conversion.salvage,
                "binary input: convert what is whole of a truncated or damaged file (a warning says how much)");
  cli->add_option("--io-threads", o->conversion.io_threads, "threads decoding AEDAT4 or CSV/TXT input ahead of the writing")
      ->capture_default_str();
  cli->add_option("--width", o->width, "sensor width for AEDAT4 output from text input (a binary recording declares its own: another is refused)");
  cli->add_option("--height", o->height, "sensor height, as --width");
  add_ulog_options(*cli, o->ulog);
  add_topic_options(*cli, o->topics, false);
  add_dataset_options(*cli, o->datasets, false);
  cli->footer(
      "Examples:\n  evalt convert dv.aedat4 events.csv --io-threads 2\n"
      "  evalt convert events.txt events.aedat4 --width 346 --height 260 --compression zstd\n"
      "  evalt convert log.ulg flight/ --truth rtk\n  evalt convert flight.bag flight/ --events-topic /dvs/events\n"
      "  evalt convert indoor_45_2_davis_with_gt/ flight/\n");
  return {cli, [o, cli] {
            check_range("--io-threads", o->conversion.io_threads, 1, 64);
            if (is_dataset_folder(o->in)) {
              convert_dataset(*o, *cli);
              return;
            }
            if (any_dataset_option(*cli)) throw ConfigError("--layout and the other dataset options are for a dataset folder");
            if (is_ulog_path(o->in)) {
              convert_ulog(*o, *cli);
              return;
            }
            ulog_mapping(o->ulog, *cli, false);  // a ULog option on events would be ignored; --imu-topic is the bag's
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
            conversion.events_topic = o->topics.events;
            if (cli->count("--imu-topic") > 0) conversion.imu_topic = o->ulog.mapping.imu_topic;
            conversion.pose_topic = o->topics.pose;
            const std::filesystem::path out = o->out;
            if (o->out.ends_with('/') || out.extension().empty() || std::filesystem::is_directory(out)) {
              convert_recording(*o, conversion);
            } else {
              check_outputs(std::vector<std::filesystem::path>{o->out}, std::vector<std::filesystem::path>{o->in});
              convert_event_file(o->in, o->out, conversion);
            }
            if (!salvaged.empty()) warn(o->in, salvaged);
          }};
}

}  // namespace evalt::app
