#pragma once
/// @file
/// The altitude trace: one row per slice, as `evalt run --out` writes it and `evalt eval`
/// reads it back. Columns, in this order (the file contract's first nine, then ours):
/// `t_us,window_ms,events,features,vectors,altitude_raw_m,altitude_m,process_ms,slack_ms`,
/// `gt_m` (when there is ground truth), `skip` (why a slice has no estimate),
/// `altitude_raw_sigma_m,altitude_sigma_m,state,velocity_source,mean_flow_px,sigma_inflation`,
/// and `events_used` when the
/// run sheds load (the events accumulated; read as `events` when absent). Altitudes keep
/// nine significant digits, so that `eval` on a trace reproduces `run`'s figures.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "evalt/pipeline/slice_result.hpp"

namespace evalt {

/// One row of the trace CSV.
struct TraceRow {
  std::int64_t t_us = 0;  ///< the slice's mid-time
  double window_ms = 0;
  std::int64_t events = 0;
  std::int64_t features = 0, vectors = 0;
  std::optional<double> altitude_raw_m, altitude_m;
  double process_ms = 0, slack_ms = 0;
  std::optional<double> gt_m;  ///< the truth interpolated at `t_us`
  SkipReason skip = SkipReason::none;
  std::optional<double> altitude_raw_sigma_m, altitude_sigma_m;
  /// Of the output; a trace without the column reads as fresh where it has an altitude.
  AltitudeState state = AltitudeState::none;
  VelocitySource velocity_source = VelocitySource::none;  ///< where the estimate's velocity came from
  std::int64_t events_used = 0;                           ///< of `events`, accumulated (fewer under load shedding)
  double mean_flow_px = 0;                                ///< the mean derotated flow, pixels (0: none)
  double sigma_inflation = 1;                             ///< how far the consistency check widened the output's sigma

  static TraceRow from(const SliceResult& r);
};

/// Writes trace rows as they come (constant memory); the file appears under its final name
/// only on `close()`.
class TraceCsvWriter final {
public:
  /// Creates the output; `with_truth` adds the `gt_m` column, `with_events_used` the
  /// `events_used` column (last). Throws `InputError`.
  TraceCsvWriter(const std::filesystem::path& path, bool with_truth, bool with_events_used = false);
  ~TraceCsvWriter();
  TraceCsvWriter(TraceCsvWriter&&) noexcept;
  TraceCsvWriter& operator=(TraceCsvWriter&&) noexcept;

  void write(const TraceRow& row);
  void close();

private:
  struct State;
  std::unique_ptr<State> state_;
};

void write_trace_csv(const std::filesystem::path& path, std::span<const TraceRow> trace, bool with_truth,
                     bool with_events_used = false);
/// Reads a trace CSV (columns found by name; `features`, `vectors`, `altitude_raw_m`,
/// `process_ms`, `slack_ms`, `gt_m`, `skip`, `events_used`, `mean_flow_px` and `sigma_inflation`
/// may be absent). Throws
/// `InputError`.
std::vector<TraceRow> read_trace_csv(const std::filesystem::path& path);

}  // namespace evalt
