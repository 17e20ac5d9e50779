#pragma once
/// @file
/// The pipeline over a whole recorded (or simulated) flight, as `evalt run` does it: the
/// sensor logs pushed first, then the events batch by batch, one trace row per slice.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "evalt/core/event_source.hpp"
#include "evalt/core/samples.hpp"
#include "evalt/evaluation/metrics.hpp"
#include "evalt/evaluation/trace.hpp"
#include "evalt/geometry/camera_model.hpp"
#include "evalt/pipeline/pipeline_config.hpp"

namespace evalt {

/// run_flight's extras.
struct FlightRunOptions {
  /// A folder for one PNG per slice (`write_flow_frame`), created when missing; empty: none.
  std::filesystem::path video_dir;
  /// Called after each batch with the events pushed so far and the newest event's time.
  std::function<void(std::int64_t events, std::int64_t last_t_us)> progress;
};

/// A finished run.
struct FlightRun {
  std::vector<TraceRow> trace;  ///< one row per slice, `gt_m` from the logs' truth
  PipelineConfig config;        ///< as run (prepared for the camera)
};

/// Runs `config` over the flight. Throws what the source, the pipeline or the video writer
/// throw (`InputError`, `ConfigError`).
FlightRun run_flight(const CameraModel& camera, EventSource& events, const FlightLogs& logs,
                     const PipelineConfig& config, const FlightRunOptions& options = {});

/// Where `write_run_outputs` puts a run's files; an empty path skips that file.
struct RunOutputs {
  std::filesystem::path trace;   ///< trace CSV
  std::filesystem::path report;  ///< report JSON, with the run's settings
  std::filesystem::path plot;    ///< altitude plot PNG
  std::string plot_title;
};

/// Writes the trace (with `gt_m` when `truth` is not empty), the report and the plot. Each file
/// appears complete or not at all; throws `InputError` when one cannot be written.
void write_run_outputs(const FlightRun& run, const Metrics& metrics, std::span<const GroundTruthSample> truth,
                       const RunOutputs& outputs);

}  // namespace evalt
