// evalt: altitude above ground from an event camera's optical flow. Exit codes (the file
// contract): 0 success, 2 bad input or usage (one line on stderr), 1 internal error.

#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/core/utils/logger.hpp>

#include "commands.hpp"
#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/version.hpp"

namespace {

constexpr int exit_bad_input = 2;
constexpr int exit_internal = 1;

}  // namespace

int main(int argc, char** argv) {
  // Errors reach the user as one line of ours; OpenCV's own warnings would add lines to stderr.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  evalt::remove_partial_outputs_on_interrupt();
  CLI::App app{"evalt: altitude above ground from an event camera's optical flow"};
  app.require_subcommand(0, 1);
  // For the docs' tests, hidden from --help: that each example parses, that each option is documented.
  bool parse_only = false, list_options = false;
  app.add_flag("--parse-only", parse_only, "parse the command line, then exit 0 without running the command")
      ->group("");
  app.add_flag("--list-options", list_options, "print each command's options, one per line")->group("");
  // Added again after those: CLI11 2.1 ends every group but the last with a blank line, hidden ones too.
  app.set_help_flag("-h,--help", "Print this help message and exit");
  app.set_version_flag("--version", std::string("evalt ") + EVALT_VERSION);
  const std::vector<evalt::app::Command> commands = {
      evalt::app::add_info_command(app),  evalt::app::add_convert_command(app), evalt::app::add_simulate_command(app),
      evalt::app::add_run_command(app),   evalt::app::add_eval_command(app),    evalt::app::add_bench_command(app),
      evalt::app::add_study_command(app), evalt::app::add_live_command(app),    evalt::app::add_frames_command(app),
  };
  evalt::app::check_integer_options(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "evalt: " << evalt::app::one_line(e.what()) << " (see evalt --help)\n";
    return exit_bad_input;
  }

  if (list_options) {
    std::cout << evalt::app::option_list(app);
    return 0;
  }
  try {
    for (const auto& command : commands) {
      if (*command.cli) {
        if (parse_only) return 0;  // parsed: its errors were exit 2 as ever, and no command still is
        command.run();
        return 0;
      }
    }
    std::cerr << app.help();  // no command: usage, as for any other usage error
    return exit_bad_input;
  } catch (const evalt::Error& e) {
    std::cerr << "evalt: " << evalt::app::one_line(e.what()) << '\n';
    return exit_bad_input;
  } catch (const std::exception& e) {
    std::cerr << "evalt: internal error: " << evalt::app::one_line(e.what()) << '\n';
    return exit_internal;
  }
}
