#pragma once
/// @file
/// The pipeline over a whole recorded (or simulated) flight, as `evalt run` does it: the
/// sensor logs pushed first, then the events batch by batch, one trace row per slice.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

#include "evalt/core/event_source.hpp"
#include "evalt/core/samples.hpp"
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
FlightRun run_flight(const CameraModel& camera, EventSource& events, const FlightLogs& logs, const PipelineConfig& config,
                     const FlightRunOptions& options = {});

}  // namespace evalt
