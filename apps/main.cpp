// evalt: altitude above ground from an event camera's optical flow. Exit codes (the file
// contract): 0 success, 2 bad input or usage (one line on stderr), 1 internal error.

#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/core/utils/logger.hpp>
#include <unistd.h>

#include "commands.hpp"
#include "evalt/core/error.hpp"
#include "evalt/version.hpp"

namespace {

constexpr int exit_bad_input = 2;
constexpr int exit_internal = 1;

/// The contract promises one line per error: control characters from file contents must not
/// break it.
std::string one_line(std::string text) {
  for (char& c : text) {
    if (static_cast<unsigned char>(c) < 0x20) c = ' ';
  }
  return text;
}

}  // namespace

bool evalt::app::stderr_is_terminal() { return isatty(fileno(stderr)) != 0; }

int main(int argc, char** argv) {
  // Errors reach the user as one line of ours; OpenCV's own warnings would add lines to stderr.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  CLI::App app{"evalt: altitude above ground from an event camera's optical flow"};
  app.set_version_flag("--version", std::string("evalt ") + EVALT_VERSION);
  app.require_subcommand(0, 1);
  const std::vector<evalt::app::Command> commands = {
      evalt::app::add_info_command(app), evalt::app::add_convert_command(app), evalt::app::add_simulate_command(app),
      evalt::app::add_run_command(app),  evalt::app::add_eval_command(app),    evalt::app::add_bench_command(app),
  };

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "evalt: " << one_line(e.what()) << " (see evalt --help)\n";
    return exit_bad_input;
  }

  try {
    for (const auto& command : commands) {
      if (*command.cli) {
        command.run();
        return 0;
      }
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
