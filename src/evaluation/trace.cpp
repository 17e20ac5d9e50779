#include "evalt/evaluation/trace.hpp"

#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/io/text/headered_csv.hpp"

namespace evalt {
namespace {

std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string altitude(const std::optional<double>& v) {
  if (!v) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", *v);
  return buf;
}

std::string sigma(const std::optional<double>& v) {
  if (!v) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", *v);
  return buf;
}

}  // namespace

TraceRow TraceRow::from(const SliceResult& r) {
  TraceRow row;
  row.t_us = r.t_us;
  row.window_ms = static_cast<double>(r.window_us) * 1e-3;
  row.events = static_cast<std::int64_t>(r.events);
  row.events_used = static_cast<std::int64_t>(r.events_used);
  row.features = static_cast<std::int64_t>(r.features);
  row.vectors = static_cast<std::int64_t>(r.vectors);
  row.altitude_raw_m = r.altitude_raw_m;
  row.altitude_m = r.altitude_m;
  row.process_ms = r.process_ms;
  row.slack_ms = r.slack_ms;
  row.skip = r.skip_reason;
  row.altitude_raw_sigma_m = r.altitude_raw_sigma_m;
  row.altitude_sigma_m = r.altitude_sigma_m;
  row.state = r.state;
  row.velocity_source = r.velocity_source;
  row.mean_flow_px = r.mean_flow_px;
  row.sigma_inflation = r.sigma_inflation;
  return row;
}

struct TraceCsvWriter::State {
  AtomicOutputFile file;
  bool with_truth, with_events_used;
  std::string buffer;
  State(const std::filesystem::path& p, bool truth, bool used) : file(p), with_truth(truth), with_events_used(used) {}
};

TraceCsvWriter::TraceCsvWriter(const std::filesystem::path& path, bool with_truth, bool with_events_used)
    : state_(std::make_unique<State>(path, with_truth, with_events_used)) {
  state_->buffer = "t_us,window_ms,events,features,vectors,altitude_raw_m,altitude_m,process_ms,slack_ms";
  state_->buffer += with_truth ? ",gt_m,skip" : ",skip";
  state_->buffer += ",altitude_raw_sigma_m,altitude_sigma_m,state,velocity_source,mean_flow_px,sigma_inflation";
  // Last, and only when the run sheds: the contract's columns stay as they were.
  state_->buffer += with_events_used ? ",events_used\n" : "\n";
}

TraceCsvWriter::~TraceCsvWriter() = default;
TraceCsvWriter::TraceCsvWriter(TraceCsvWriter&&) noexcept = default;
TraceCsvWriter& TraceCsvWriter::operator=(TraceCsvWriter&&) noexcept = default;

void TraceCsvWriter::write(const TraceRow& r) {
  std::string& b = state_->buffer;
  b += std::to_string(r.t_us) + ',' + number(r.window_ms) + ',' + std::to_string(r.events) + ',' +
       std::to_string(r.features) + ',' + std::to_string(r.vectors) + ',' + altitude(r.altitude_raw_m) + ',' +
       altitude(r.altitude_m) + ',' + number(r.process_ms) + ',' + number(r.slack_ms);
  if (state_->with_truth) b += ',' + altitude(r.gt_m);
  b += ',';
  b += to_string(r.skip);
  b += ',' + sigma(r.altitude_raw_sigma_m) + ',' + sigma(r.altitude_sigma_m) + ',';
  b += to_string(r.state);
  b += ',';
  b += to_string(r.velocity_source);
  b += ',' + number(r.mean_flow_px) + ',' + number(r.sigma_inflation);
  if (state_->with_events_used) b += ',' + std::to_string(r.events_used);
  b += '\n';
  if (b.size() > (std::size_t{1} << 16)) {
    state_->file.write(b);
    b.clear();
  }
}

void TraceCsvWriter::close() {
  state_->file.write(state_->buffer);
  state_->buffer.clear();
  state_->file.commit();
}

void write_trace_csv(const std::filesystem::path& path, std::span<const TraceRow> trace, bool with_truth,
                     bool with_events_used) {
  TraceCsvWriter writer(path, with_truth, with_events_used);
  for (const TraceRow& r : trace) writer.write(r);
  writer.close();
}

std::vector<TraceRow> read_trace_csv(const std::filesystem::path& path) {
  static constexpr std::string_view required[] = {"t_us", "window_ms", "events", "altitude_m"};
  static constexpr std::string_view optional[] = {"features",
                                                  "vectors",
                                                  "altitude_raw_m",
                                                  "process_ms",
                                                  "slack_ms",
                                                  "gt_m",
                                                  "skip",
                                                  "altitude_raw_sigma_m",
                                                  "altitude_sigma_m",
                                                  "state",
                                                  "velocity_source",
                                                  "events_used",
                                                  "mean_flow_px",
                                                  "sigma_inflation"};
  HeaderedCsvReader csv(path, required, optional);
  std::vector<TraceRow> rows;
  while (csv.next()) {
    TraceRow r;
    r.t_us = csv.time_us(0);
    r.window_ms = csv.number(1);
    r.events = static_cast<std::int64_t>(csv.number(2));
    r.altitude_m = csv.number_or_empty(3);
    r.features = static_cast<std::int64_t>(csv.optional_number(0).value_or(0));
    r.vectors = static_cast<std::int64_t>(csv.optional_number(1).value_or(0));
    r.altitude_raw_m = csv.optional_number(2);
    r.process_ms = csv.optional_number(3).value_or(0);
    r.slack_ms = csv.optional_number(4).value_or(0);
    r.gt_m = csv.optional_number(5);
    try {
      r.skip = parse_skip_reason(csv.optional_text(6));
    } catch (const ConfigError& e) {
      csv.fail(std::string("column 'skip': ") + e.what());
    }
    r.altitude_raw_sigma_m = csv.optional_number(7);
    r.altitude_sigma_m = csv.optional_number(8);
    const std::string_view state = csv.optional_text(9);
    try {
      r.state =
          state.empty() ? (r.altitude_m ? AltitudeState::fresh : AltitudeState::none) : parse_altitude_state(state);
    } catch (const ConfigError& e) {
      csv.fail(std::string("column 'state': ") + e.what());
    }
    try {
      r.velocity_source = parse_velocity_source(csv.optional_text(10));
    } catch (const ConfigError& e) {
      csv.fail(std::string("column 'velocity_source': ") + e.what());
    }
    r.events_used = static_cast<std::int64_t>(csv.optional_number(11).value_or(static_cast<double>(r.events)));
    r.mean_flow_px = csv.optional_number(12).value_or(0);
    r.sigma_inflation = csv.optional_number(13).value_or(1);
    rows.push_back(r);
  }
  return rows;
}

}  // namespace evalt
