#include "evalt/evaluation/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>
#include <vector>

namespace evalt {
namespace {

using TruthEstimatePairs = std::vector<std::pair<double, std::optional<double>>>;

const GroundTruthSample* nearest_phase(std::span<const GroundTruthSample> truth, std::int64_t t) {
  const auto it = std::lower_bound(truth.begin(), truth.end(), t,
                                   [](const GroundTruthSample& g, std::int64_t v) { return g.t < v; });
  if (it == truth.end()) return truth.empty() ? nullptr : &truth.back();
  if (it == truth.begin()) return &*it;
  return (it->t - t) < (t - std::prev(it)->t) ? &*it : &*std::prev(it);
}

ErrorMetrics errors(const TruthEstimatePairs& pairs) {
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

}  // namespace

std::optional<double> truth_at(std::span<const GroundTruthSample> truth, std::int64_t t) {
  if (truth.empty() || t < truth.front().t || t > truth.back().t) return std::nullopt;
  const auto it = std::lower_bound(truth.begin(), truth.end(), t,
                                   [](const GroundTruthSample& g, std::int64_t v) { return g.t < v; });
  if (it->t == t) return it->altitude;
  const auto& b = *it;
  const auto& a = *std::prev(it);
  const double f = static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t);
  return a.altitude + f * (b.altitude - a.altitude);
}

Metrics evaluate(std::span<const TraceRow> trace, std::span<const GroundTruthSample> truth, double min_gt_m) {
  Metrics m;
  m.min_gt_m = min_gt_m;
  m.slices = static_cast<std::int64_t>(trace.size());
  TruthEstimatePairs all;
  std::map<std::string, TruthEstimatePairs> phases;
  std::int64_t realtime = 0;
  double process = 0;
  for (const TraceRow& r : trace) {
    m.events_total += r.events;
    if (r.window_ms > 0) m.peak_meps = std::max(m.peak_meps, static_cast<double>(r.events) / (r.window_ms * 1e3));
    realtime += r.slack_ms >= 0 ? 1 : 0;
    process += r.process_ms;
    const auto gt = truth_at(truth, r.t_us);
    if (!gt || *gt < min_gt_m) continue;
    all.emplace_back(*gt, r.altitude_m);
    if (const GroundTruthSample* g = nearest_phase(truth, r.t_us); g && !g->phase.empty()) {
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

}  // namespace evalt
