#pragma once
// `evalt run` and `evalt eval`: thin drivers of the library's Pipeline and evaluation.

#include <cstdint>
#include <string>

namespace evalt::app {

struct RunOptions {
  std::string flight, events, imu, telemetry, rtk, camera, config;
  std::string out, report, plot, video;  // video: a folder of PNG frames
  int threads = 0;  // 0: all
  std::int64_t time_offset_us = 0;
  double min_gt_m = 1.0;
};

/// Runs the pipeline over a recorded flight; prints the summary. Throws evalt errors.
void run(const RunOptions& options);

struct EvalOptions {
  std::string trace, rtk, report;
  std::int64_t time_offset_us = 0;
  double min_gt_m = 1.0;
};

void eval(const EvalOptions& options);

}  // namespace evalt::app
