#include "evalt/pipeline/evaluation.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/io/sample_csv.hpp"
#include "../io/text_input.hpp"

namespace evalt {

TraceRow TraceRow::from(const SliceResult& r) {
  TraceRow row;
  row.t_us = r.t_us;
  row.window_ms = static_cast<double>(r.window_us) * 1e-3;
  row.events = static_cast<std::int64_t>(r.events);
  row.features = static_cast<std::int64_t>(r.features);
  row.vectors = static_cast<std::int64_t>(r.vectors);
  row.altitude_raw_m = r.altitude_raw_m;
  row.altitude_m = r.altitude_m;
  row.process_ms = r.process_ms;
  row.slack_ms = r.slack_ms;
  row.skip = std::string(r.skip_reason);
  return row;
}

std::optional<double> truth_at(std::span<const GroundTruthSample> truth, std::int64_t t, std::int64_t offset_us) {
  if (truth.empty()) return std::nullopt;
  const std::int64_t tt = t - offset_us;
  if (tt < truth.front().t || tt > truth.back().t) return std::nullopt;
  const auto it = std::lower_bound(truth.begin(), truth.end(), tt, [](const GroundTruthSample& g, std::int64_t v) { return g.t < v; });
  if (it->t == tt) return it->altitude;
  const auto& b = *it;
  const auto& a = *std::prev(it);
  const double f = static_cast<double>(tt - a.t) / static_cast<double>(b.t - a.t);
  return a.altitude + f * (b.altitude - a.altitude);
}

namespace {

const GroundTruthSample* nearest_phase(std::span<const GroundTruthSample> truth, std::int64_t t) {
  const auto it = std::lower_bound(truth.begin(), truth.end(), t, [](const GroundTruthSample& g, std::int64_t v) { return g.t < v; });
  if (it == truth.end()) return truth.empty() ? nullptr : &truth.back();
  if (it == truth.begin()) return &*it;
  return (it->t - t) < (t - std::prev(it)->t) ? &*it : &*std::prev(it);
}

ErrorMetrics errors(const std::vector<std::pair<double, std::optional<double>>>& pairs) {
  ErrorMetrics m;
  std::vector<double> rel;
  double abs_sum = 0, sq_sum = 0;
  for (const auto& [gt, est] : pairs) {
    ++m.eligible;
    if (!est) continue;
    ++m.estimated;
    const double e = *est - gt;
    rel.push_back(std::abs(e) / gt);
    abs_sum += std::abs(e);
    sq_sum += e * e;
  }
  m.coverage = m.eligible > 0 ? static_cast<double>(m.estimated) / static_cast<double>(m.eligible) : 0.0;
  if (rel.empty()) return m;
  const double n = static_cast<double>(rel.size());
  m.mre = std::accumulate(rel.begin(), rel.end(), 0.0) / n;
  m.mae_m = abs_sum / n;
  m.rmse_m = std::sqrt(sq_sum / n);
  std::sort(rel.begin(), rel.end());
  m.p90_rel_error = rel[std::min(rel.size() - 1, static_cast<std::size_t>(std::ceil(0.9 * n)) - 1)];
  return m;
}

std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

/// Altitudes keep nine digits, so that `eval` on a trace reproduces `run`'s figures.
std::string opt(const std::optional<double>& v) {
  if (!v) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", *v);
  return buf;
}

}  // namespace

Metrics evaluate(std::span<const TraceRow> trace, std::span<const GroundTruthSample> truth, double min_gt_m,
                 std::int64_t offset_us) {
  Metrics m;
  m.min_gt_m = min_gt_m;
  m.slices = static_cast<std::int64_t>(trace.size());
  std::vector<std::pair<double, std::optional<double>>> all;
  std::map<std::string, std::vector<std::pair<double, std::optional<double>>>> phases;
  std::int64_t realtime = 0;
  double process = 0;
  for (const TraceRow& r : trace) {
    m.events_total += r.events;
    if (r.window_ms > 0) m.peak_meps = std::max(m.peak_meps, static_cast<double>(r.events) / (r.window_ms * 1e3));
    realtime += r.slack_ms >= 0 ? 1 : 0;
    process += r.process_ms;
    const auto gt = truth_at(truth, r.t_us, offset_us);
    if (!gt || *gt < min_gt_m) continue;
    all.emplace_back(*gt, r.altitude_m);
    if (const GroundTruthSample* g = nearest_phase(truth, r.t_us - offset_us); g && !g->phase.empty()) {
      phases[g->phase].emplace_back(*gt, r.altitude_m);
    }
  }
  if (!trace.empty()) {
    const TraceRow &first = trace.front(), &last = trace.back();
    m.duration_s = static_cast<double>(last.t_us - first.t_us) * 1e-6 + 0.5e-3 * (first.window_ms + last.window_ms);
    m.realtime_fraction = static_cast<double>(realtime) / static_cast<double>(trace.size());
    m.mean_process_ms = process / static_cast<double>(trace.size());
  }
  m.mean_meps = m.duration_s > 0 ? static_cast<double>(m.events_total) / m.duration_s * 1e-6 : 0.0;
  m.error = errors(all);
  for (const auto& [name, pairs] : phases) m.per_phase[name] = errors(pairs);
  return m;
}

void write_trace_csv(const std::filesystem::path& path, std::span<const TraceRow> trace, bool with_truth) {
  std::string text = "t_us,window_ms,events,features,vectors,altitude_raw_m,altitude_m,process_ms,slack_ms";
  text += with_truth ? ",gt_m,skip\n" : ",skip\n";
  for (const TraceRow& r : trace) {
    text += std::to_string(r.t_us) + ',' + number(r.window_ms) + ',' + std::to_string(r.events) + ',' +
            std::to_string(r.features) + ',' + std::to_string(r.vectors) + ',' + opt(r.altitude_raw_m) + ',' +
            opt(r.altitude_m) + ',' + number(r.process_ms) + ',' + number(r.slack_ms);
    if (with_truth) text += ',' + opt(r.gt_m);
    text += ',' + r.skip + '\n';
  }
  AtomicOutputFile file(path);
  file.write(text);
  file.commit();
}

std::vector<TraceRow> read_trace_csv(const std::filesystem::path& path) {
  io_detail::LineSource lines(path);
  std::string_view line;
  std::vector<std::string_view> fields;
  std::vector<std::string> names;
  while (lines.next(line)) {
    if (io_detail::is_blank_or_comment(line)) continue;
    io_detail::split_commas(line, fields);
    for (const auto f : fields) names.emplace_back(f);
    break;
  }
  const auto column = [&](const char* n, bool required) -> int {
    const auto it = std::find(names.begin(), names.end(), n);
    if (it == names.end()) {
      if (required) throw InputError(path.string(), InputError::Unit::line, 1, std::string("trace lacks column '") + n + "'");
      return -1;
    }
    return static_cast<int>(it - names.begin());
  };
  if (names.empty()) throw InputError(path.string(), "empty trace file");
  const int c_t = column("t_us", true), c_w = column("window_ms", true), c_e = column("events", true);
  const int c_f = column("features", false), c_v = column("vectors", false), c_raw = column("altitude_raw_m", false);
  const int c_alt = column("altitude_m", true), c_p = column("process_ms", false), c_s = column("slack_ms", false);
  std::vector<TraceRow> rows;
  std::int64_t last_t = std::numeric_limits<std::int64_t>::min();
  while (lines.next(line)) {
    if (io_detail::is_blank_or_comment(line)) continue;
    io_detail::split_commas(line, fields);
    if (fields.size() < names.size() - 1) lines.fail("row has " + std::to_string(fields.size()) + " columns, the header " + std::to_string(names.size()));
    const auto num = [&](int c, const char* what) -> std::optional<double> {
      if (c < 0 || static_cast<std::size_t>(c) >= fields.size() || fields[static_cast<std::size_t>(c)].empty()) return std::nullopt;
      const std::string_view f = fields[static_cast<std::size_t>(c)];
      double v = 0;
      const auto [p, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
      if (ec != std::errc{} || p != f.data() + f.size() || !std::isfinite(v)) {
        lines.fail(std::string("bad value '") + std::string(f) + "' in column '" + what + "'");
      }
      return v;
    };
    TraceRow r;
    const auto t = num(c_t, "t_us");
    if (!t) lines.fail("empty t_us");
    r.t_us = static_cast<std::int64_t>(*t);
    if (r.t_us < last_t) lines.fail("t_us goes back in time");
    last_t = r.t_us;
    r.window_ms = num(c_w, "window_ms").value_or(0);
    r.events = static_cast<std::int64_t>(num(c_e, "events").value_or(0));
    r.features = static_cast<std::int64_t>(num(c_f, "features").value_or(0));
    r.vectors = static_cast<std::int64_t>(num(c_v, "vectors").value_or(0));
    r.altitude_raw_m = num(c_raw, "altitude_raw_m");
    r.altitude_m = num(c_alt, "altitude_m");
    r.process_ms = num(c_p, "process_ms").value_or(0);
    r.slack_ms = num(c_s, "slack_ms").value_or(0);
    rows.push_back(r);
  }
  return rows;
}

std::string report_json(const Metrics& m, const std::string& settings_json) {
  std::string j = "{\n";
  const auto kv = [&](const char* k, const std::string& v, bool comma = true) { j += std::string("  \"") + k + "\": " + v + (comma ? ",\n" : "\n"); };
  kv("events_total", std::to_string(m.events_total));
  kv("duration_s", number(m.duration_s));
  kv("slices", std::to_string(m.slices));
  kv("mean_meps", number(m.mean_meps));
  kv("peak_meps", number(m.peak_meps));
  const bool have = m.error.estimated > 0;
  kv("mre", have ? number(m.error.mre) : "null");
  kv("mae_m", have ? number(m.error.mae_m) : "null");
  kv("rmse_m", have ? number(m.error.rmse_m) : "null");
  kv("p90_rel_error", have ? number(m.error.p90_rel_error) : "null");
  kv("coverage", number(m.error.coverage));
  kv("min_gt_m", number(m.min_gt_m));
  kv("realtime_fraction", number(m.realtime_fraction));
  kv("mean_process_ms", number(m.mean_process_ms));
  std::string phases = "{";
  for (const auto& [name, e] : m.per_phase) {
    if (phases.size() > 1) phases += ", ";
    phases += "\"" + name + "\": {\"mre\": " + (e.estimated ? number(e.mre) : "null") + ", \"mae_m\": " +
              (e.estimated ? number(e.mae_m) : "null") + ", \"coverage\": " + number(e.coverage) +
              ", \"slices\": " + std::to_string(e.eligible) + "}";
  }
  phases += "}";
  kv("per_phase", phases);
  kv("settings", settings_json, false);
  j += "}\n";
  return j;
}

std::string summary_text(const Metrics& m) {
  char buf[1024];
  std::string s;
  std::snprintf(buf, sizeof buf, "events     %lld over %.2f s, %lld slices; mean %.2f MEPS, peak %.2f MEPS\n",
                static_cast<long long>(m.events_total), m.duration_s, static_cast<long long>(m.slices), m.mean_meps, m.peak_meps);
  s += buf;
  if (m.error.eligible > 0) {
    std::snprintf(buf, sizeof buf, "accuracy   MRE %.1f %%, MAE %.2f m, RMSE %.2f m, p90 %.1f %% (truth >= %.1f m)\n",
                  100 * m.error.mre, m.error.mae_m, m.error.rmse_m, 100 * m.error.p90_rel_error, m.min_gt_m);
    s += buf;
    std::snprintf(buf, sizeof buf, "coverage   %.1f %% of %lld slices with truth\n", 100 * m.error.coverage,
                  static_cast<long long>(m.error.eligible));
    s += buf;
    for (const auto& [name, e] : m.per_phase) {
      std::snprintf(buf, sizeof buf, "  %-9s MRE %5.1f %%, coverage %5.1f %% (%lld slices)\n", name.c_str(), 100 * e.mre,
                    100 * e.coverage, static_cast<long long>(e.eligible));
      s += buf;
    }
  } else {
    s += "accuracy   no ground truth at or above the floor\n";
  }
  std::snprintf(buf, sizeof buf, "real time  %.1f %% of slices within their window, mean %.2f ms per slice\n",
                100 * m.realtime_fraction, m.mean_process_ms);
  s += buf;
  return s;
}

}  // namespace evalt
