// `evalt study SPEC --out DIR`: simulated flights times pipeline variants, each flight a job of
// its own (`--cell ID`), N at a time or written out for GNU parallel or a Slurm array.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "evalt/core/error.hpp"
#include "evalt/study/study.hpp"
#include "evalt/study/study_jobs.hpp"

namespace evalt::app {

Command add_study_command(CLI::App& app) {
  struct Options {
    std::string spec, out, emit_jobs, cell, spec_hash;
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
  // Hidden: what a study writes into its jobs' command lines, the hash of the spec it read.
  cli->add_option("--spec-hash", o->spec_hash, "run only where the spec still has this content hash")->group("");
  cli->footer(
      "Examples:\n  evalt study data/studies/smoke.yaml --out study/ -j 2\n"
      "  evalt study data/studies/sensitivity.yaml --out sensitivity/ --emit-jobs jobs.txt\n"
      "  evalt study data/studies/sensitivity.yaml --out sensitivity/ --collect\n");
  return {cli, [o] {
            check_range("--jobs", o->jobs, 1, 256);
            if (!o->emit_jobs.empty() + o->collect + !o->cell.empty() > 1) {
              throw ConfigError("give at most one of --emit-jobs, --collect and --cell");
            }
            const StudySpec spec = read_study_spec(o->spec, o->spec_hash);
            check_study_folder(o->out);
            const StudyFlight* cell = find_study_flight(spec, o->cell);
            if (!o->cell.empty() && cell == nullptr) {
              throw ConfigError("--cell " + o->cell + ": no such flight in the spec");
            }
            create_study_folder(o->out);
            if (cell != nullptr) {
              claim_study_folder(o->out, spec);
              run_study_job(spec, o->out, *cell);  // its flight locked, the study being its parent's
              return;
            }
            // Locked before the folder is claimed: two studies started at once cannot both find
            // it unclaimed.
            const StudyLock lock = lock_study_folder(o->out);
            claim_study_folder(o->out, spec);
            const std::vector<const StudyFlight*> todo = study_flights_to_run(spec, o->out);
            const std::size_t done_before = spec.flights.size() - todo.size();
            if (!o->emit_jobs.empty()) {
              write_study_jobs(o->emit_jobs, spec, o->out, todo);
              const std::string collect = shell_command_line({"evalt", "study", o->spec, "--out", o->out, "--collect"});
              std::printf(
                  "study %s: %zu jobs (one flight and its %zu variants each) in %s; %zu flights already done; "
                  "then: %s\n",
                  spec.name.c_str(), todo.size(), spec.variants.size(), o->emit_jobs.c_str(), done_before,
                  collect.c_str());
              return;
            }
            std::size_t failed = 0;
            if (!o->collect) {
              StudyJobOptions options;
              options.jobs = o->jobs;
              const bool tty = stderr_is_terminal() && !todo.empty();
              if (tty) {
                options.progress = [&](std::size_t ended, std::size_t running) {
                  std::fprintf(stderr, "\rstudy %s: %zu of %zu flights done, %zu running  ", spec.name.c_str(),
                               done_before + ended, spec.flights.size(), running);
                };
              }
              failed = run_study_jobs(spec, o->out, todo, options);
              if (tty) std::fprintf(stderr, "\n");
            }
            const StudyCollection got = write_study_outputs(spec, o->out);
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
            // A result missing with no job failed (a job of another spec, one killed, a --collect
            // before the jobs ran) is no finished study either.
            if (got.missing > 0) {
              std::string which;
              for (const std::string& m : got.missing_results) which.append(which.empty() ? "" : ", ").append(m);
              if (got.missing > static_cast<std::int64_t>(got.missing_results.size())) which += ", ...";
              throw InputError(o->out, std::to_string(got.missing) + " of " +
                                           std::to_string(spec.flights.size() * spec.variants.size()) +
                                           " results missing (" + which + "); run the study again to run them");
            }
          }};
}

}  // namespace evalt::app
