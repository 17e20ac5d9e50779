#include "evalt/evaluation/flight_run.hpp"

#include <system_error>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/evaluation/flow_video.hpp"
#include "evalt/evaluation/plot.hpp"
#include "evalt/evaluation/report.hpp"
#include "evalt/pipeline/pipeline.hpp"

namespace evalt {

FlightRun run_flight(const CameraModel& camera, EventSource& events, const FlightLogs& logs,
                     const PipelineConfig& config, const FlightRunOptions& options) {
  namespace fs = std::filesystem;
  FlightRun run;
  const bool video = !options.video_dir.empty();
  if (video) {
    std::error_code ec;
    fs::create_directories(options.video_dir, ec);
    if (ec) throw InputError(options.video_dir.string(), "cannot create the video folder: " + ec.message());
  }
  const Pipeline* pipeline_ptr = nullptr;
  Pipeline pipeline(config, camera, [&](const SliceResult& r) {
    run.trace.push_back(TraceRow::from(r));
    if (video && pipeline_ptr != nullptr) {
      write_flow_frame(options.video_dir / flow_frame_name(run.trace.size()), pipeline_ptr->edge_image(),
                       pipeline_ptr->flow(), pipeline_ptr->kept(), r);
    }
  });
  pipeline_ptr = &pipeline;
  pipeline.push_imu(logs.imu);
  pipeline.push_telemetry(logs.telemetry);

  EventBuffer batch;
  std::int64_t count = 0;
  while (events.read(batch)) {
    if (batch.empty()) continue;
    count += static_cast<std::int64_t>(batch.size());
    pipeline.push_events(batch);
    if (options.progress) options.progress(count, batch.back().t);
  }
  pipeline.finish();
  run.config = pipeline.config();
  for (TraceRow& r : run.trace) r.gt_m = truth_at(logs.truth, r.t_us);
  return run;
}

void write_run_outputs(const FlightRun& run, const Metrics& metrics, std::span<const GroundTruthSample> truth,
                       const RunOutputs& outputs) {
  if (!outputs.trace.empty()) write_trace_csv(outputs.trace, run.trace, !truth.empty());
  if (!outputs.report.empty()) {
    AtomicOutputFile f(outputs.report);
    f.write(report_json(metrics, settings_json(run.config)));
    f.commit();
  }
  if (!outputs.plot.empty()) write_altitude_plot(outputs.plot, run.trace, truth, outputs.plot_title);
}

}  // namespace evalt
