// `evalt study SPEC --out DIR`: simulated flights times pipeline variants, each flight a job of
// its own (`--cell ID`), N at a time or written out for GNU parallel or a Slurm array.
#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <spawn.h>
#include <sys/wait.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif
#include <unistd.h>

#include "commands.hpp"
#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/study/study.hpp"

extern char** environ;

namespace evalt::app {

namespace {

namespace fs = std::filesystem;

/// `text` quoted for a POSIX shell.
std::string shell_quoted(const std::string& text) {
  std::string out = "'";
  for (const char c : text) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

/// This program's own path, for the jobs it starts or writes out.
std::string self_path() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw ConfigError("evalt study: cannot find its own executable (/proc/self/exe): " + ec.message());
  return self.string();
}

std::vector<std::string> cell_command(const std::string& self, const fs::path& spec, const fs::path& out,
                                      const StudyFlight& flight) {
  return {self, "study", fs::absolute(spec).string(), "--out", fs::absolute(out).string(), "--cell", flight.id};
}

/// Set in the environment of the jobs a study starts itself: they end when it ends.
constexpr const char* parent_variable = "EVALT_STUDY_PARENT";

pid_t spawn(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::string mark = std::string(parent_variable) + "=" + std::to_string(::getpid());
  std::vector<char*> env;
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::strncmp(*e, parent_variable, std::strlen(parent_variable)) != 0) env.push_back(*e);
  }
  env.push_back(mark.data());
  env.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], nullptr, nullptr, args.data(), env.data());
  if (rc != 0) throw ConfigError("evalt study: cannot start a job: " + std::string(std::strerror(rc)));
  return pid;
}

}  // namespace

Command add_study_command(CLI::App& app) {
  struct Options {
    std::string spec, out, emit_jobs, cell;
    int jobs = 1;
    bool collect = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli = app.add_subcommand(
      "study", "Simulated flights times pipeline variants (a spec's grid): results.csv and summary.md, resumable");
  cli->add_option("spec", o->spec, "study spec YAML (see data/studies/)")->required();
  cli->add_option("--out", o->out, "folder of the study's results")->required();
  cli->add_option("-j,--jobs", o->jobs, "flights simulated and run at a time, each a process")->capture_default_str();
  cli->add_option("--emit-jobs", o->emit_jobs,
                  "write one shell command per flight still to run into this file, and run none");
  cli->add_flag("--collect", o->collect, "write results.csv and summary.md from the results found, and run none");
  cli->add_option("--cell", o->cell, "run one flight (an id of the grid) and its variants, in this process");
  return {cli, [o] {
            check_range("--jobs", o->jobs, 1, 256);
            if (!o->emit_jobs.empty() + o->collect + !o->cell.empty() > 1) {
              throw ConfigError("give at most one of --emit-jobs, --collect and --cell");
            }
            const StudySpec spec = read_study_spec(o->spec);
            const fs::path out = o->out;
            std::error_code ec;
            if (fs::exists(out, ec) && !fs::is_directory(out, ec))
              throw InputError(o->out, "exists and is not a folder");
            const auto cell = std::find_if(spec.flights.begin(), spec.flights.end(),
                                           [&](const StudyFlight& f) { return f.id == o->cell; });
            if (!o->cell.empty() && cell == spec.flights.end()) {
              throw ConfigError("--cell " + o->cell + ": no such flight in the spec");
            }
            fs::create_directories(out / "cells", ec);
            if (ec) throw InputError(o->out, "cannot create the folder: " + ec.message());

            if (!o->cell.empty()) {
#ifdef __linux__
              // A job this study started ends with it: a killed study leaves no flight running
              // to race the next call on the same folder.
              if (const char* parent = std::getenv(parent_variable)) {
                ::prctl(PR_SET_PDEATHSIG, SIGTERM);
                if (std::to_string(::getppid()) != parent) return;  // already gone
              }
#endif
              cv::setNumThreads(1);  // the jobs are the parallelism
              run_study_flight(spec, out, *cell);
              return;
            }
            std::vector<const StudyFlight*> todo;
            for (const StudyFlight& f : spec.flights) {
              if (!study_flight_done(spec, out, f)) todo.push_back(&f);
            }
            const std::size_t done_before = spec.flights.size() - todo.size();
            if (!o->emit_jobs.empty()) {
              const std::string self = self_path();
              std::string text;
              for (const StudyFlight* f : todo) {
                std::string line;
                for (const auto& word : cell_command(self, o->spec, out, *f)) {
                  line.append(line.empty() ? "" : " ").append(shell_quoted(word));
                }
                text += line + "\n";
              }
              AtomicOutputFile file(o->emit_jobs);
              file.write(text);
              file.commit();
              std::printf(
                  "study %s: %zu jobs (one flight and its %zu variants each) in %s; %zu flights already done; "
                  "then: evalt study %s --out %s --collect\n",
                  spec.name.c_str(), todo.size(), spec.variants.size(), o->emit_jobs.c_str(), done_before,
                  o->spec.c_str(), o->out.c_str());
              return;
            }
            std::size_t failed = 0;
            if (!o->collect && !todo.empty()) {
              const std::string self = self_path();
              const bool tty = stderr_is_terminal();
              std::map<pid_t, const StudyFlight*> running;
              std::size_t next = 0, finished = 0;
              const auto show = [&] {
                if (tty) {
                  std::fprintf(stderr, "\rstudy %s: %zu of %zu flights done, %zu running  ", spec.name.c_str(),
                               done_before + finished, spec.flights.size(), running.size());
                }
              };
              show();
              while (next < todo.size() || !running.empty()) {
                while (next < todo.size() && running.size() < static_cast<std::size_t>(o->jobs)) {
                  const StudyFlight* f = todo[next++];
                  running.emplace(spawn(cell_command(self, o->spec, out, *f)), f);
                }
                show();
                int status = 0;
                const pid_t pid = ::waitpid(-1, &status, 0);
                if (pid < 0) {
                  if (errno == EINTR) continue;
                  throw ConfigError("evalt study: waiting for a job: " + std::string(std::strerror(errno)));
                }
                if (running.erase(pid) == 0) continue;
                ++finished;
                if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) ++failed;
              }
              if (tty) std::fprintf(stderr, "\n");
            }
            const StudyCollection got = write_study_outputs(spec, out);
            std::printf(
                "study %s: %zu flights x %zu variants; %zu flights run, %zu already done; %lld results in "
                "%s/results.csv and %s/summary.md",
                spec.name.c_str(), spec.flights.size(), spec.variants.size(), o->collect ? std::size_t{0} : todo.size(),
                done_before, static_cast<long long>(got.rows), o->out.c_str(), o->out.c_str());
            std::printf(got.missing > 0 ? "; %lld missing\n" : "\n", static_cast<long long>(got.missing));
            if (failed > 0) {
              throw InputError(o->spec, std::to_string(failed) +
                                            " flights failed (their errors above); run again to "
                                            "retry them");
            }
          }};
}

}  // namespace evalt::app
