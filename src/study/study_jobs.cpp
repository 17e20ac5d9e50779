#include "evalt/study/study_jobs.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <system_error>
#include <thread>

#include <fcntl.h>
#include <opencv2/core/utility.hpp>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif
#include <unistd.h>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"

extern char** environ;

namespace evalt {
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

}  // namespace

std::string shell_command_line(const std::vector<std::string>& words) {
  std::string line;
  for (const std::string& word : words) {
    const bool plain = !word.empty() && std::all_of(word.begin(), word.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || (c != 0 && std::strchr("_-./:=@%+,", c) != nullptr);
    });
    line.append(line.empty() ? "" : " ").append(plain ? word : shell_quoted(word));
  }
  return line;
}

namespace {

/// This program's own path, for the jobs it starts or writes out.
std::string self_path() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw ConfigError("evalt study: cannot find its own executable (/proc/self/exe): " + ec.message());
  return self.string();
}

/// Set in the environment of the jobs a study starts itself: they end when it ends.
constexpr const char* parent_variable = "EVALT_STUDY_PARENT";
/// Set there too: the threads of each job's simulation.
constexpr const char* threads_variable = "EVALT_STUDY_THREADS";

bool is_variable(const char* entry, const char* name) {
  const std::size_t n = std::strlen(name);
  return std::strncmp(entry, name, n) == 0 && entry[n] == '=';
}

pid_t spawn(const std::vector<std::string>& argv, int threads) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::string mark = std::string(parent_variable) + "=" + std::to_string(::getpid());
  std::string share = std::string(threads_variable) + "=" + std::to_string(threads);
  std::vector<char*> env;
  for (char** e = environ; *e != nullptr; ++e) {
    if (!is_variable(*e, parent_variable) && !is_variable(*e, threads_variable)) env.push_back(*e);
  }
  env.push_back(mark.data());
  env.push_back(share.data());
  env.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], nullptr, nullptr, args.data(), env.data());
  if (rc != 0) throw ConfigError("evalt study: cannot start a job: " + std::string(std::strerror(rc)));
  return pid;
}

}  // namespace

void check_study_folder(const fs::path& out) {
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) throw InputError(out.string(), "exists and is not a folder");
}

void create_study_folder(const fs::path& out) {
  std::error_code ec;
  fs::create_directories(out / "cells", ec);
  if (ec) throw InputError(out.string(), "cannot create the folder: " + ec.message());
}

void claim_study_folder(const fs::path& out, const StudySpec& spec) {
  std::error_code ec;
  const fs::path self = fs::weakly_canonical(fs::absolute(spec.path, ec), ec);
  const fs::path record = out / "study-spec.txt";
  std::ifstream in(record, std::ios::binary);
  if (in) {
    std::string line;
    std::getline(in, line);
    const std::string prefix = "spec: ";
    const std::string recorded = line.rfind(prefix, 0) == 0 ? line.substr(prefix.size()) : line;
    if (recorded == self.string()) return;
    throw InputError(out.string(), "holds the study of " + recorded + " (study-spec.txt), not of " + self.string() +
                                       ": give another --out, or remove the folder");
  }
  AtomicOutputFile file(record);
  file.write("spec: " + self.string() + "\n");
  file.commit();
}

StudyLock::StudyLock(const fs::path& file, const std::string& held, bool wait) {
  // Close-on-exec: the jobs a study starts take no part in its lock, and outlive none of it.
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(file.string(), "cannot open the lock file: " + std::string(std::strerror(errno)));
  int rc = 0;
  while ((rc = ::flock(fd_, wait ? LOCK_EX : LOCK_EX | LOCK_NB)) != 0 && errno == EINTR) {}
  if (rc != 0) {
    const int error = errno;
    ::close(fd_);
    throw InputError(file.string(), error == EWOULDBLOCK ? held : "cannot lock: " + std::string(std::strerror(error)));
  }
}

StudyLock::~StudyLock() { ::close(fd_); }

StudyLock lock_study_folder(const fs::path& out) {
  return StudyLock(out / "lock", "another evalt study is running into this folder: wait for it, or give another --out");
}

const StudyFlight* find_study_flight(const StudySpec& spec, std::string_view id) {
  const auto found =
      std::find_if(spec.flights.begin(), spec.flights.end(), [&](const StudyFlight& f) { return f.id == id; });
  return found == spec.flights.end() ? nullptr : &*found;
}

std::vector<const StudyFlight*> study_flights_to_run(const StudySpec& spec, const fs::path& out) {
  std::vector<const StudyFlight*> todo;
  for (const StudyFlight& f : spec.flights) {
    if (!study_flight_done(spec, out, f)) todo.push_back(&f);
  }
  return todo;
}

std::vector<std::string> study_job_command(const StudySpec& spec, const fs::path& out, const StudyFlight& flight,
                                           const fs::path& program) {
  return {program.empty() ? self_path() : program.string(),
          "study",
          fs::absolute(spec.path).string(),
          "--out",
          fs::absolute(out).string(),
          "--cell",
          flight.id,
          "--spec-hash",
          spec.hash};
}

void write_study_jobs(const fs::path& jobs_file, const StudySpec& spec, const fs::path& out,
                      const std::vector<const StudyFlight*>& flights, const fs::path& program) {
  // Found once, and before anything is written: a study that cannot name itself writes no jobs.
  const fs::path self = program.empty() ? fs::path(self_path()) : program;
  std::string text;
  for (const StudyFlight* f : flights) {
    std::string line;
    for (const auto& word : study_job_command(spec, out, *f, self)) {
      line.append(line.empty() ? "" : " ").append(shell_quoted(word));
    }
    text += line + "\n";
  }
  AtomicOutputFile file(jobs_file);
  file.write(text);
  file.commit();
}

std::size_t run_study_jobs(const StudySpec& spec, const fs::path& out, const std::vector<const StudyFlight*>& flights,
                           const StudyJobOptions& options) {
  if (flights.empty()) return 0;
  const fs::path self = options.program.empty() ? fs::path(self_path()) : options.program;
  std::map<pid_t, const StudyFlight*> running;
  std::size_t next = 0, ended = 0, failed = 0;
  const int threads = study_job_threads(options.jobs, flights.size(), std::thread::hardware_concurrency());
  const auto show = [&] {
    if (options.progress) options.progress(ended, running.size());
  };
  show();
  while (next < flights.size() || !running.empty()) {
    while (next < flights.size() && running.size() < static_cast<std::size_t>(options.jobs)) {
      const StudyFlight* f = flights[next++];
      running.emplace(spawn(study_job_command(spec, out, *f, self), threads), f);
    }
    show();
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw ConfigError("evalt study: waiting for a job: " + std::string(std::strerror(errno)));
    }
    if (running.erase(pid) == 0) continue;
    ++ended;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) ++failed;
  }
  return failed;
}

bool run_study_job(const StudySpec& spec, const fs::path& out, const StudyFlight& flight) {
#ifdef __linux__
  // A job this study started ends with it: a killed study leaves no flight running to race the
  // next call on the same folder.
  if (const char* parent = std::getenv(parent_variable)) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (std::to_string(::getppid()) != parent) return false;  // already gone
  }
#endif
  // The simulation takes the job's share of the cores; the variants then run on one OpenCV
  // thread as they always have (their own threads are their configs'). The events are the same
  // for any share.
  const char* share = std::getenv(threads_variable);
  const int threads = share != nullptr ? std::atoi(share) : 1;
  cv::setNumThreads(std::clamp(threads, 1, 1024));
  run_study_flight(spec, out, flight, [](const StudyVariant&) { cv::setNumThreads(1); });
  return true;
}

int study_job_threads(int jobs, std::size_t flights, unsigned cores) {
  const auto at_once = std::max<std::size_t>(1, std::min(static_cast<std::size_t>(std::max(1, jobs)), flights));
  return static_cast<int>(std::max<std::size_t>(1, cores / at_once));
}

}  // namespace evalt
