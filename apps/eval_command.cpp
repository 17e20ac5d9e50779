// `evalt eval`: the metrics of an existing trace against ground truth. Depends on the
// evaluation and io areas only, no stage.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/evaluation/metrics.hpp"
#include "evalt/evaluation/report.hpp"
#include "evalt/evaluation/trace.hpp"
#include "evalt/io/flights/sample_csv.hpp"

namespace evalt::app {

Command add_eval_command(CLI::App& app) {
  struct Options {
    std::string trace, rtk, report;
    std::int64_t time_offset_us = 0;
    double min_gt_m = 1.0;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli = app.add_subcommand("eval", "Error of an altitude trace against ground truth");
  cli->add_option("--trace", o->trace, "trace CSV from evalt run")->required();
  cli->add_option("--rtk", o->rtk, "ground truth CSV")->required();
  cli->add_option("--report", o->report, "report JSON to write");
  cli->add_option("--min-gt", o->min_gt_m, "errors only where the truth is at least this, metres")
      ->capture_default_str();
  cli->add_option("--time-offset-us", o->time_offset_us, "added to the RTK timestamps")->capture_default_str();
  cli->footer(
      "Examples:\n  evalt eval --trace trace.csv --rtk flight/rtk.csv\n"
      "  evalt eval --trace trace.csv --rtk rtk.csv --report report.json --min-gt 5\n");
  return {cli, [o] {
            check_range("--min-gt", o->min_gt_m, 0, 1e5);
            check_outputs(std::vector<std::filesystem::path>{o->report}, std::vector<std::filesystem::path>{o->trace, o->rtk});
            const auto trace = read_trace_csv(o->trace);
            auto truth = read_ground_truth_csv(o->rtk);
            if (truth.empty()) throw InputError(o->rtk, "no ground-truth samples");
            shift_times(truth, o->time_offset_us);
            const Metrics m = evaluate(trace, truth, o->min_gt_m);
            if (!o->report.empty()) {
              AtomicOutputFile f(o->report);
              f.write(report_json(m));
              f.commit();
            }
            std::fputs(summary_text(m).c_str(), stdout);
          }};
}

}  // namespace evalt::app
