// `evalt convert IN OUT`: events between AEDAT4 and CSV.
#include <memory>
#include <string>

#include "commands.hpp"
#include "evalt/core/error.hpp"
#include "evalt/io/event_file.hpp"

namespace evalt::app {

Command add_convert_command(CLI::App& app) {
  struct Options {
    std::string in, out;
    EventFileConversion conversion;
    int width = 0, height = 0;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli =
      app.add_subcommand("convert", "Convert events between AEDAT4, CSV and TXT (by the output's extension)");
  cli->add_option("IN", o->in, "input event file (.aedat4, .csv or .txt)")->required();
  cli->add_option("OUT", o->out, "output event file (.aedat4, .csv or .txt)")->required();
  cli->add_option("--compression", o->conversion.compression, "AEDAT4 output: none, lz4, lz4-high, zstd, zstd-high")
      ->capture_default_str();
  cli->add_flag("--salvage", o->conversion.salvage,
                "AEDAT4 input: convert what is whole of a truncated or damaged file (a warning says how much)");
  cli->add_option("--width", o->width, "sensor width for AEDAT4 output from text input");
  cli->add_option("--height", o->height, "sensor height for AEDAT4 output from text input");
  return {cli, [o, cli] {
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
            convert_event_file(o->in, o->out, conversion);
            if (!salvaged.empty()) warn(o->in, salvaged);
          }};
}

}  // namespace evalt::app
