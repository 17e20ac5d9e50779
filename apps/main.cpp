// evalt: altitude above ground from an event camera's optical flow. Exit codes (the file
// contract): 0 success, 2 bad input or usage (one line on stderr), 1 internal error.

#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/utils/logger.hpp>
#include <unistd.h>

#include "commands.hpp"
#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/version.hpp"

namespace {

constexpr int exit_bad_input = 2;
constexpr int exit_internal = 1;

/// Length of the valid UTF-8 sequence at `text[i]` that encodes a printable character (1 for
/// printable ASCII), or 0.
std::size_t printable_at(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char c = byte(i);
  if (c >= 0x20 && c < 0x7f) return 1;
  const std::size_t n = c >= 0xc2 && c <= 0xdf ? 2 : c >= 0xe0 && c <= 0xef ? 3 : c >= 0xf0 && c <= 0xf4 ? 4 : 0;
  if (n == 0 || i + n > text.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xc0) != 0x80) return 0;
  }
  return n;
}

/// The contract promises one readable line per error: bytes from file contents that are not
/// printable text (control characters, binary data, broken UTF-8) are written as \xNN.
std::string one_line(std::string_view text) {
  constexpr std::size_t longest = 1000;  // a binary "line" echoed whole could be megabytes
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    if (out.size() >= longest) {
      out += " [...]";
      break;
    }
    if (const std::size_t n = printable_at(text, i); n > 0) {
      out.append(text.substr(i, n));
      i += n;
      continue;
    }
    char code[8];
    std::snprintf(code, sizeof code, "\\x%02x", static_cast<unsigned char>(text[i]));
    out += code;
    ++i;
  }
  return out;
}

}  // namespace

bool evalt::app::stderr_is_terminal() { return isatty(fileno(stderr)) != 0; }

void evalt::app::warn(const std::string& file, const std::string& message) {
  std::cerr << "evalt: warning: " << one_line(file + ": " + message) << '\n';
}

void evalt::app::check_range(const char* option, double value, double lo, double hi) {
  if (value >= lo && value <= hi) return;
  char text[160];
  std::snprintf(text, sizeof text, "%s must be in [%g, %g], got %g", option, lo, hi, value);
  throw evalt::ConfigError(text);
}

int main(int argc, char** argv) {
  // Errors reach the user as one line of ours; OpenCV's own warnings would add lines to stderr.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  evalt::remove_partial_outputs_on_interrupt();
  CLI::App app{"evalt: altitude above ground from an event camera's optical flow"};
  app.set_version_flag("--version", std::string("evalt ") + EVALT_VERSION);
  app.require_subcommand(0, 1);
  const std::vector<evalt::app::Command> commands = {
      evalt::app::add_info_command(app),  evalt::app::add_convert_command(app), evalt::app::add_simulate_command(app),
      evalt::app::add_run_command(app),   evalt::app::add_eval_command(app),    evalt::app::add_bench_command(app),
      evalt::app::add_study_command(app), evalt::app::add_live_command(app),    evalt::app::add_frames_command(app),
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
    std::cerr << app.help();  // no command: usage, as for any other usage error
    return exit_bad_input;
  } catch (const evalt::Error& e) {
    std::cerr << "evalt: " << one_line(e.what()) << '\n';
    return exit_bad_input;
  } catch (const std::exception& e) {
    std::cerr << "evalt: internal error: " << one_line(e.what()) << '\n';
    return exit_internal;
  }
}
