// The evalt command line: a thin user of the library. Exit codes (contract): 0 success,
// 2 bad input or usage (one line on stderr), 1 internal error.

#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "evalt/core/error.hpp"
#include "evalt/io/event_file_info.hpp"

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
  const char* res_kind = info.resolution_declared ? "declared" : "bounding box of events";
  if (json) {
    std::printf(
        "{\"file\": \"%s\", \"format\": \"%s\", \"compression\": \"%s\", \"streams\": [{\"name\": \"events\", "
        "\"type\": \"events\", \"width\": %d, \"height\": %d, \"resolution_declared\": %s, \"events\": %lld, "
        "\"on_events\": %lld, \"first_t_us\": %lld, \"last_t_us\": %lld, \"duration_s\": %.6f, "
        "\"mean_meps\": %.6f}]}\n",
        json_escape(file).c_str(), info.format.c_str(), info.compression.c_str(), info.resolution.width, info.resolution.height,
        info.resolution_declared ? "true" : "false", static_cast<long long>(info.event_count),
        static_cast<long long>(info.on_count), static_cast<long long>(info.first_t),
        static_cast<long long>(info.last_t), info.duration_s(), info.mean_meps());
    return;
  }
  std::printf("file:        %s\n", file.c_str());
  std::printf("format:      %s, compression %s\n", info.format.c_str(), info.compression.c_str());
  std::printf("stream:      events\n");
  std::printf("resolution:  %dx%d (%s)\n", info.resolution.width, info.resolution.height, res_kind);
  std::printf("events:      %lld (%lld ON)\n", static_cast<long long>(info.event_count),
              static_cast<long long>(info.on_count));
  if (info.event_count > 0) {
    std::printf("time:        %lld .. %lld us (%.6f s)\n", static_cast<long long>(info.first_t),
                static_cast<long long>(info.last_t), info.duration_s());
    std::printf("mean rate:   %.3f MEPS\n", info.mean_meps());
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"evalt: altitude above ground from an event camera's optical flow"};
  app.set_version_flag("--version", "evalt 0.1.0");
  app.require_subcommand(0, 1);

  auto* info_cmd = app.add_subcommand("info", "Describe an event file (CSV or TXT events)");
  std::string info_file;
  bool info_json = false;
  info_cmd->add_option("FILE", info_file, "event file")->required();
  info_cmd->add_flag("--json", info_json, "machine-readable output");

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
      print_info(info_file, evalt::describe_event_file(info_file), info_json);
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
