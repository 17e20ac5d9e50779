#include "evalt/evaluation/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

/// The histogram's bin ratio: 1.0005, bins 0.05 % wide.
const double log_bin_ratio = std::log1p(5e-4);

std::int32_t bin_of(double rel) {
  if (!(rel > 0)) return std::numeric_limits<std::int32_t>::min();
  if (!std::isfinite(rel)) return std::numeric_limits<std::int32_t>::max();
  return static_cast<std::int32_t>(std::floor(std::log(rel) / log_bin_ratio));  // |log| <= 745: fits
}

/// The nearest-rank 90th percentile's rank (1-based) among `n` values.
std::size_t p90_rank(std::int64_t n) {
  const auto k = static_cast<std::size_t>(std::ceil(0.9 * static_cast<double>(n)));
  return std::clamp<std::size_t>(k, 1, static_cast<std::size_t>(n));
}

const GroundTruthSample* nearest_phase(std::span<const GroundTruthSample> truth, std::int64_t t) {
  const auto it = std::lower_bound(truth.begin(), truth.end(), t,
                                   [](const GroundTruthSample& g, std::int64_t v) { return g.t < v; });
  if (it == truth.end()) return truth.empty() ? nullptr : &truth.back();
  if (it == truth.begin()) return &*it;
  return (it->t - t) < (t - std::prev(it)->t) ? &*it : &*std::prev(it);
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

TruthCursor::TruthCursor(SampleSource<GroundTruthSample>& truth)
    : source_(&truth), last_t_(std::numeric_limits<std::int64_t>::min()) {
  if (const GroundTruthSample* g = source_->next()) {
    after_ = *g;
    has_after_ = true;
  }
}

TruthCursor::Reading TruthCursor::at(std::int64_t t) {
  if (t < last_t_) {
    throw ConfigError("TruthCursor: asked at " + std::to_string(t) + " us after " + std::to_string(last_t_));
  }
  last_t_ = t;
  while (has_after_ && after_.t < t) {
    std::swap(before_, after_);
    has_before_ = true;
    const GroundTruthSample* g = source_->next();
    has_after_ = g != nullptr;
    if (g) after_ = *g;
  }
  Reading r;
  if (!has_after_ || (!has_before_ && t < after_.t)) return r;  // outside the samples
  if (after_.t == t || !has_before_) {
    r.altitude = after_.altitude;
    r.phase = after_.phase;
    return r;
  }
  const double f = static_cast<double>(t - before_.t) / static_cast<double>(after_.t - before_.t);
  r.altitude = before_.altitude + f * (after_.altitude - before_.altitude);
  r.phase = (after_.t - t) < (t - before_.t) ? after_.phase : before_.phase;
  return r;
}

void ErrorAccumulator::add(double truth_m, std::optional<double> estimate_m) {
  ++m_.eligible;
  if (!estimate_m) return;
  ++m_.estimated;
  const double e = *estimate_m - truth_m;
  const double rel = std::abs(e) / truth_m;
  rel_sum_ += rel;
  abs_sum_ += std::abs(e);
  sq_sum_ += e * e;
  if (exact_ && rel_.size() < exact_p90_up_to) {
    rel_.push_back(rel);
  } else if (exact_) {
    exact_ = false;
    std::vector<double>().swap(rel_);
  }
  Bin& b = bins_[bin_of(rel)];
  b.max = b.count == 0 ? rel : std::max(b.max, rel);
  ++b.count;
}

ErrorMetrics ErrorAccumulator::result() const {
  ErrorMetrics m = m_;
  m.coverage = m.eligible > 0 ? static_cast<double>(m.estimated) / static_cast<double>(m.eligible) : 0.0;
  if (m.estimated == 0) return m;
  const double n = static_cast<double>(m.estimated);
  m.mre = rel_sum_ / n;
  m.mae_m = abs_sum_ / n;
  m.rmse_m = std::sqrt(sq_sum_ / n);
  const std::size_t rank = p90_rank(m.estimated);
  if (exact_) {
    std::vector<double> sorted = rel_;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(rank - 1), sorted.end());
    m.p90_rel_error = sorted[rank - 1];
    return m;
  }
  std::int64_t seen = 0;
  for (const auto& [index, bin] : bins_) {
    seen += bin.count;
    if (seen >= static_cast<std::int64_t>(rank)) {
      m.p90_rel_error = bin.max;
      break;
    }
  }
  return m;
}

MetricsAccumulator::MetricsAccumulator(double min_gt_m) { m_.min_gt_m = min_gt_m; }

void MetricsAccumulator::add(const TraceRow& r, std::optional<double> truth_m, std::string_view phase) {
  ++m_.slices;
  m_.events_total += r.events;
  m_.events_used += r.events_used;
  m_.slices_shed += r.events_used < r.events ? 1 : 0;
  if (r.window_ms > 0) m_.peak_meps = std::max(m_.peak_meps, static_cast<double>(r.events) / (r.window_ms * 1e3));
  realtime_ += r.slack_ms >= 0 ? 1 : 0;
  process_ += r.process_ms;
  if (!first_) first_ = r;
  last_ = r;
  if (!truth_m || *truth_m < m_.min_gt_m || !(*truth_m > 0)) return;  // no relative error at or below 0
  all_.add(*truth_m, r.altitude_m);
  raw_.add(*truth_m, r.altitude_raw_m);
  if (r.altitude_m) {
    fresh_ += r.state == AltitudeState::fresh ? 1 : 0;
    held_ += r.state == AltitudeState::held ? 1 : 0;
    if (r.altitude_sigma_m) {
      ++with_sigma_;
      within_2sigma_ += std::abs(*r.altitude_m - *truth_m) <= 2 * *r.altitude_sigma_m ? 1 : 0;
    }
  }
  if (phase.empty()) return;
  auto it = phases_.find(phase);
  if (it == phases_.end()) it = phases_.emplace(std::string(phase), ErrorAccumulator{}).first;
  it->second.add(*truth_m, r.altitude_m);
}

Metrics MetricsAccumulator::result() const {
  Metrics m = m_;
  if (first_) {
    m.duration_s =
        static_cast<double>(last_->t_us - first_->t_us) * 1e-6 + 0.5e-3 * (first_->window_ms + last_->window_ms);
    m.realtime_fraction = static_cast<double>(realtime_) / static_cast<double>(m.slices);
    m.mean_process_ms = process_ / static_cast<double>(m.slices);
  }
  m.mean_meps = m.duration_s > 0 ? static_cast<double>(m.events_total) / m.duration_s * 1e-6 : 0.0;
  m.error = all_.result();
  m.raw = raw_.result();
  if (m.error.estimated > 0 && m.raw.estimated > 0) m.filter_gain = m.raw.mre - m.error.mre;
  if (m.error.eligible > 0) {
    m.fresh_fraction = static_cast<double>(fresh_) / static_cast<double>(m.error.eligible);
    m.held_fraction = static_cast<double>(held_) / static_cast<double>(m.error.eligible);
  }
  if (with_sigma_ > 0) m.within_2sigma = static_cast<double>(within_2sigma_) / static_cast<double>(with_sigma_);
  for (const auto& [name, errors] : phases_) m.per_phase[name] = errors.result();
  return m;
}

Metrics evaluate(std::span<const TraceRow> trace, std::span<const GroundTruthSample> truth, double min_gt_m) {
  MetricsAccumulator metrics(min_gt_m);
  for (const TraceRow& r : trace) {
    const auto gt = truth_at(truth, r.t_us);
    const GroundTruthSample* g = gt ? nearest_phase(truth, r.t_us) : nullptr;
    metrics.add(r, gt, g != nullptr ? std::string_view(g->phase) : std::string_view());
  }
  return metrics.result();
}

}  // namespace evalt
