// Running a study's flights: each simulated once, with its faults, and run by every variant
// whose result is missing.
#include "evalt/study/study.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/evaluation/flight_run.hpp"
#include "evalt/evaluation/metrics.hpp"
#include "evalt/evaluation/report.hpp"
#include "evalt/evaluation/throughput.hpp"
#include "evalt/io/flights/flight_folder.hpp"
#include "evalt/io/flights/sample_csv.hpp"
#include "evalt/study/study_jobs.hpp"

namespace evalt {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

}  // namespace

void apply_faults(FlightLogs& logs, const StudyFaults& faults) {
  const double bias = faults.gyro_bias_deg_s * std::numbers::pi / 180;
  for (ImuSample& s : logs.imu) s.gx += bias, s.gy += bias, s.gz += bias;
  for (TelemetrySample& s : logs.telemetry) {
    s.airspeed += faults.airspeed_error_m_s;
    if (!faults.ground_velocity) s.groundspeed = s.vn = s.ve = s.vd = std::nullopt;
  }
  const auto drop = [](auto& samples, double seconds) {
    if (samples.empty() || seconds <= 0) return;
    const std::int64_t mid = samples.front().t + (samples.back().t - samples.front().t) / 2;
    const auto half = static_cast<std::int64_t>(std::llround(seconds * 0.5e6));
    std::erase_if(samples, [&](const auto& s) { return s.t >= mid - half && s.t < mid + half; });
  };
  drop(logs.telemetry, faults.telemetry_dropout_s);
  drop(logs.imu, faults.imu_dropout_s);
  const auto offset = static_cast<std::int64_t>(std::llround(faults.time_offset_ms * 1e3));
  shift_times(logs.imu, offset);
  shift_times(logs.telemetry, offset);
}

fs::path study_result_path(const fs::path& out, const StudyFlight& flight, const StudyVariant& variant) {
  return out / "cells" / flight.id / (variant.id + ".json");
}

bool study_flight_done(const StudySpec& spec, const fs::path& out, const StudyFlight& flight) {
  std::error_code ec;
  return std::all_of(spec.variants.begin(), spec.variants.end(),
                     [&](const StudyVariant& v) { return fs::is_regular_file(study_result_path(out, flight, v), ec); });
}

void run_study_flight(const StudySpec& spec, const fs::path& out, const StudyFlight& flight,
                      const std::function<void(const StudyVariant&)>& progress) {
  if (study_flight_done(spec, out, flight)) return;
  const fs::path cell = out / "cells" / flight.id;
  const fs::path scratch = cell / "flight";
  std::error_code ec;
  fs::create_directories(cell, ec);
  if (ec) throw InputError(cell.string(), "cannot create the folder: " + ec.message());
  // One process per flight at a time: a second (the same job run twice at once, or the job of a
  // killed study not yet gone when the study is called again) would remove the first's scratch
  // flight under it. It waits, and finds the flight done or half-done.
  const StudyLock lock(cell / "lock", "flight " + flight.id + " is being run by another process", true);
  if (study_flight_done(spec, out, flight)) return;  // by the one that held the lock
  fs::remove_all(scratch, ec);                         // a killed run's half-written flight
  // A failed flight leaves no simulated flight behind.
  struct Scratch {
    const fs::path& path;
    ~Scratch() {
      std::error_code ignored;
      fs::remove_all(path, ignored);
    }
  } remove_at_exit{scratch};
  {
    sim::FlightSimulator simulator(flight.simulator);
    FlightLogs logs = simulator.logs();
    apply_faults(logs, flight.faults);
    write_flight_folder(scratch, simulator.camera(), simulator, logs);
  }
  const std::vector<GroundTruthSample> truth = read_ground_truth_csv(scratch / "rtk.csv");
  Json params = Json::object();
  for (const auto& [k, v] : flight.params) params[k] = v;
  for (const StudyVariant& variant : spec.variants) {
    const fs::path result = study_result_path(out, flight, variant);
    if (fs::is_regular_file(result, ec)) continue;
    if (progress) progress(variant);
    RecordedFlight recorded = read_flight_folder(scratch);
    FlightRunOptions options;
    options.keep_trace = true;
    options.min_gt_m = spec.min_gt_m;
    // A densified stream moves copies to the neighbours, so densify 1 must not densify at all.
    std::optional<DensifiedEventSource> dense;
    if (flight.densify != 1) dense.emplace(*recorded.events, flight.densify, recorded.camera.resolution);
    EventSource& events = dense ? static_cast<EventSource&>(*dense) : *recorded.events;
    const FlightRun run = run_flight(recorded.camera, events, recorded.sensors(), variant.config, options);
    std::vector<TraceRow> raw = run.trace;
    for (TraceRow& r : raw) r.altitude_m = r.altitude_raw_m;
    const ErrorMetrics raw_error = evaluate(raw, truth, spec.min_gt_m).error;
    Json j = Json::object();
    j["flight_id"] = flight.id;
    j["flight"] = params;
    j["variant"] = variant.name;
    j["variant_id"] = variant.id;
    j["overrides"] = variant.overrides;
    j["report"] = Json::parse(report_json(run.metrics, settings_json(run.config)));
    j["mre_raw"] = raw_error.estimated > 0 ? Json(raw_error.mre) : Json(nullptr);
    j["coverage_raw"] = raw_error.eligible > 0 ? Json(raw_error.coverage) : Json(nullptr);
    AtomicOutputFile f(result);
    f.write(j.dump(2));
    f.write("\n");
    f.commit();
  }
}

}  // namespace evalt
