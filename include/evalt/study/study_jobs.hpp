#pragma once
/// @file
/// A study's flights as jobs: each flight simulated and run by its variants in a process of its
/// own (`evalt study SPEC --out DIR --cell ID`), a few at a time on this machine, or written out
/// as shell commands for GNU parallel or a Slurm array. Processes rather than threads: a flight
/// that fails or is killed takes no other with it, and as each result is written whole or not at
/// all, a study called again resumes where it stopped.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "evalt/study/study.hpp"

namespace evalt {

/// Throws `InputError` unless `out` can hold a study's results: absent, or a folder.
void check_study_folder(const std::filesystem::path& out);

/// Creates `out` and its `cells` folder, where each flight's results are kept; throws
/// `InputError` where it cannot.
void create_study_folder(const std::filesystem::path& out);

/// Records `spec` as the study of `out` (`out/study-spec.txt`, its spec's absolute path) where
/// none is yet, and throws `InputError` naming both specs where another spec's study is there:
/// two studies into one folder would mix their results.csv and summary.md. The same spec edited
/// is the same study (it resumes).
void claim_study_folder(const std::filesystem::path& out, const StudySpec& spec);

/// An advisory lock (flock(2)) on a file, held while this object lives, and not by the processes
/// it starts.
class StudyLock {
public:
  /// Takes the lock, waiting for another holder to let go where `wait`; without, throws
  /// `InputError` naming `file` and `held` where another holds it. Throws too where the file
  /// cannot be opened.
  StudyLock(const std::filesystem::path& file, const std::string& held, bool wait = false);
  ~StudyLock();
  StudyLock(const StudyLock&) = delete;
  StudyLock& operator=(const StudyLock&) = delete;

private:
  int fd_ = -1;
};

/// Locks `out` (`out/lock`) against a second study run into it at the same time; throws
/// `InputError` where one is running.
StudyLock lock_study_folder(const std::filesystem::path& out);

/// The flight of `spec`'s grid whose id is `id`; nullptr where there is none.
const StudyFlight* find_study_flight(const StudySpec& spec, std::string_view id);

/// The flights of `spec` with a variant's result missing under `out`, in the grid's order.
std::vector<const StudyFlight*> study_flights_to_run(const StudySpec& spec, const std::filesystem::path& out);

/// The command line of the job that runs `flight` alone: `program study SPEC --out OUT --cell ID
/// --spec-hash HASH`, its paths absolute so that it runs from any folder; the job refuses to run
/// where the spec's bytes no longer hash to `spec.hash`. `program` empty: this process's own
/// executable (throws `ConfigError` where /proc/self/exe cannot be read).
std::vector<std::string> study_job_command(const StudySpec& spec, const std::filesystem::path& out,
                                           const StudyFlight& flight, const std::filesystem::path& program = {});

/// `words` as one command line for a POSIX shell: a word of anything but letters, digits and
/// `_-./:=@%+,` is single-quoted, as the jobs file's words are, so that a printed hint pasted
/// into a shell runs what it says whatever the paths hold.
std::string shell_command_line(const std::vector<std::string>& words);

/// Writes `jobs_file` (whole or not at all): one line per flight of `flights`, its job's
/// command line quoted for a POSIX shell. `program` as for `study_job_command`.
void write_study_jobs(const std::filesystem::path& jobs_file, const StudySpec& spec, const std::filesystem::path& out,
                      const std::vector<const StudyFlight*>& flights, const std::filesystem::path& program = {});

/// How `run_study_jobs` runs a study's flights.
struct StudyJobOptions {
  int jobs = 1;                   ///< processes at a time, each a flight and its variants
  std::filesystem::path program;  ///< the evalt executable the jobs run; empty: this process's own
  /// Called before the first job and after each start of a job or end of one, with the jobs
  /// ended and those running (a progress line for a terminal, say).
  std::function<void(std::size_t ended, std::size_t running)> progress;
};

/// Runs each flight of `flights` as a job of its own, `options.jobs` at a time, until every job
/// has ended; returns how many failed (an exit status other than 0, or a signal), whose errors
/// are on stderr. On Linux the jobs end when this process does: a killed study leaves no flight
/// running to race the next call on the same folder. Throws `ConfigError` where a job cannot be
/// started or waited for.
std::size_t run_study_jobs(const StudySpec& spec, const std::filesystem::path& out,
                           const std::vector<const StudyFlight*>& flights, const StudyJobOptions& options);

/// Runs `flight` in this process, as a job of a study does (`--cell`): its simulation on the
/// threads `run_study_jobs` gave it (`study_job_threads`; one where it was not started so), its
/// variants with OpenCV on one thread, and where `run_study_jobs` started it, bound to end with
/// that study. Returns false, running nothing, where that study has ended already.
bool run_study_job(const StudySpec& spec, const std::filesystem::path& out, const StudyFlight& flight);

/// The threads of each job's simulation when `run_study_jobs` runs `flights` flights `jobs` at a
/// time on `cores` cores: the cores shared among the jobs that run at once, at least one each.
int study_job_threads(int jobs, std::size_t flights, unsigned cores);

}  // namespace evalt
