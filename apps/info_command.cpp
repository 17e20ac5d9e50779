// `evalt info FILE`: describes an event file.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "topic_options.hpp"
#include "evalt/core/error.hpp"
#include "evalt/io/datasets/dataset_info.hpp"
#include "evalt/io/events/event_file_info.hpp"
#include "evalt/io/logs/ulog_flight.hpp"
#include "evalt/mavlink/tlog.hpp"

namespace evalt::app {

Command add_info_command(CLI::App& app) {
  struct Options {
    std::string file, layout;
    bool json = false;
    EventFileInfoOptions describe;
    TopicOptions topics;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli = app.add_subcommand(
      "info", "Describe an event recording (AEDAT 2-4, Prophesee RAW or DAT, ROS 1 or 2 bag, CSV or TXT), a public "
              "dataset's sequence, a PX4 log (.ulg) or a MAVLink telemetry log (.tlog)");
  cli->add_option("FILE", o->file, "event recording (a ROS 2 bag may be its folder), dataset folder, PX4 ULog or MAVLink .tlog")
      ->required();
  cli->add_flag("--json", o->json, "machine-readable output");
  cli->add_flag("--decode", o->describe.decode,
                "AEDAT4: decode and check every event packet instead of trusting the data table");
  cli->add_flag("--salvage", o->describe.salvage,
                "binary recordings: describe what is whole of a truncated or damaged file, and say what is not");
  cli->add_option("--io-threads", o->describe.io_threads,
                  "with --decode or --salvage, and for CSV/TXT: threads decoding AEDAT4 or text ahead of the count")
      ->capture_default_str();
  add_topic_options(*cli, o->topics, true);
  cli->add_option("--layout", o->layout, "dataset folder: uzh-fpv, ecd or mvsec-h5 (default: from its files)");
  cli->footer(
      "Examples:\n  evalt info dv.aedat4\n  evalt info dv.aedat4 --decode --json --io-threads 2\n  evalt info log.ulg\n"
      "  evalt info flight.bag --events-topic /dvs/events\n  evalt info estimates.tlog --json\n"
      "  evalt info indoor_45_2_davis_with_gt/\n");
  return {cli, [o] {
            check_range("--io-threads", o->describe.io_threads, 1, 64);
            const bool topics = !o->topics.events.empty() || !o->topics.imu.empty() || !o->topics.pose.empty();
            if (topics && (is_ulog_path(o->file) || mavlink::looks_like_tlog(o->file)))
              throw ConfigError("--events-topic, --imu-topic and --pose-topic are for ROS bags");
            if (!o->layout.empty() || is_dataset_folder(o->file)) {
              if (topics || o->describe.decode || o->describe.salvage)
                throw ConfigError("--decode, --salvage and the topics are for event recordings, not a dataset folder");
              const auto layout = o->layout.empty() ? std::nullopt : std::optional(parse_dataset_layout(o->layout));
              const DatasetInfo info = describe_dataset(o->file, layout);
              std::fputs((o->json ? dataset_info_json(info) : dataset_info_text(info)).c_str(), stdout);
              return;
            }
            if (is_ulog_path(o->file)) {
              if (o->describe.decode || o->describe.salvage) {
                throw ConfigError(
                    "--decode and --salvage are for event recordings (a cut-off ULog is read to its last whole message)");
              }
              const UlogInfo info = describe_ulog(o->file);
              std::fputs((o->json ? ulog_info_json(o->file, info) : ulog_info_text(o->file, info)).c_str(), stdout);
              if (!info.truncation.empty())
                warn(o->file, "log cut off: read to its last whole message; " + info.truncation);
              return;
            }
            // Before the event files: a .tlog has no magic, and would be read as CSV.
            if (mavlink::looks_like_tlog(o->file)) {
              if (o->describe.decode || o->describe.salvage) throw ConfigError("--decode and --salvage are for event recordings");
              const mavlink::TlogInfo tlog = mavlink::describe_tlog(o->file);
              std::fputs((o->json ? tlog_info_json(o->file, tlog) : tlog_info_text(o->file, tlog)).c_str(), stdout);
              if (tlog.damaged_at >= 0) warn(o->file, "damaged at byte " + std::to_string(tlog.damaged_at) + ": " + tlog.damage);
              return;
            }
            EventFileInfoOptions describe = o->describe;
            describe.events_topic = o->topics.events;
            describe.imu_topic = o->topics.imu;
            describe.pose_topic = o->topics.pose;
            const EventFileInfo info = describe_event_file(o->file, describe);
            const std::string text =
                o->json ? event_file_info_json(o->file, info) : event_file_info_text(o->file, info);
            std::fputs(text.c_str(), stdout);
          }};
}

}  // namespace evalt::app
