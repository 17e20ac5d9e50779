// `evalt info FILE`: describes an event file.
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "evalt/io/event_file_info.hpp"

namespace evalt::app {

Command add_info_command(CLI::App& app) {
  struct Options {
    std::string file;
    bool json = false;
    EventFileInfoOptions describe;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli = app.add_subcommand("info", "Describe an event file (AEDAT4, CSV or TXT events)");
  cli->add_option("FILE", o->file, "event file")->required();
  cli->add_flag("--json", o->json, "machine-readable output");
  cli->add_flag("--decode", o->describe.decode,
                "AEDAT4: decode and check every event packet instead of trusting the data table");
  cli->add_flag("--salvage", o->describe.salvage,
                "AEDAT4: describe what is whole of a truncated or damaged file, and say what is not");
  return {cli, [o] {
            const EventFileInfo info = describe_event_file(o->file, o->describe);
            const std::string text =
                o->json ? event_file_info_json(o->file, info) : event_file_info_text(o->file, info);
            std::fputs(text.c_str(), stdout);
          }};
}

}  // namespace evalt::app
