#pragma once
// The evalt command line: each command is a short file that declares its options, makes one
// library call and prints the result.

#include <functional>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

namespace evalt::app {

/// A registered subcommand and what to do when the user picked it.
struct Command {
  CLI::App* cli = nullptr;
  std::function<void()> run;
};

Command add_info_command(CLI::App& app);
Command add_convert_command(CLI::App& app);
Command add_simulate_command(CLI::App& app);
Command add_run_command(CLI::App& app);
Command add_eval_command(CLI::App& app);
Command add_bench_command(CLI::App& app);
Command add_study_command(CLI::App& app);
Command add_live_command(CLI::App& app);
Command add_frames_command(CLI::App& app);

/// `text` as one readable line: the contract promises one line per error, so bytes that are
/// not printable text (control characters, binary data from a file, broken UTF-8) become \xNN,
/// and a line longer than 1000 bytes is cut (" [...]").
std::string one_line(std::string_view text);

/// Every command's options, a line each: "COMMAND --long-name" ("-x" for an option with only a
/// short name, "<NAME>" for a positional argument), in the order they are declared, without the
/// help flag. For the docs' test that every option is documented.
std::string option_list(const CLI::App& app);

/// Makes every integer option of `app` and its commands take a decimal whole number within
/// its type's 64-bit range, and nothing else: out of range ("-1" for an unsigned one, a number
/// past 2^63) is a parse error naming the option, where CLI11 wraps or saturates it. A type
/// narrower than 64 bits is still checked by CLI11 ("could not convert"). Call it once every
/// command is added.
void check_integer_options(CLI::App& app);

/// True when stderr is a terminal (progress lines are for people, not for logs).
bool stderr_is_terminal();

/// Prints "warning: <file>: <message>" to stderr: the run goes on, but the user must know.
void warn(const std::string& file, const std::string& message);

/// Throws `ConfigError` "<option> must be in [lo, hi], got <value>" unless lo <= value <= hi
/// (so NaN fails too).
void check_range(const char* option, double value, double lo, double hi);

}  // namespace evalt::app
