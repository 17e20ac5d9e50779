#include "evalt/io/clock_alignment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

/// |gyro| of `log` at t0 + i step (i < n), linearly interpolated; NaN outside the log.
std::vector<double> rate_magnitude(std::span<const ImuSample> log, std::int64_t shift_us, std::int64_t t0,
                                   std::int64_t step, std::size_t n) {
  std::vector<double> out(n, std::numeric_limits<double>::quiet_NaN());
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t t = t0 + static_cast<std::int64_t>(i) * step;
    while (j + 1 < log.size() && log[j + 1].t + shift_us <= t) ++j;
    if (j + 1 >= log.size() || log[j].t + shift_us > t) continue;
    const ImuSample &a = log[j], &b = log[j + 1];
    const double f = b.t == a.t ? 0.0 : static_cast<double>(t - (a.t + shift_us)) / static_cast<double>(b.t - a.t);
    const double ma = std::sqrt(a.gx * a.gx + a.gy * a.gy + a.gz * a.gz);
    const double mb = std::sqrt(b.gx * b.gx + b.gy * b.gy + b.gz * b.gz);
    out[i] = ma + f * (mb - ma);
  }
  return out;
}

/// Changes over `lag` values (`lag` fewer); NaN where either end is.
std::vector<double> changes(const std::vector<double>& v, std::size_t lag) {
  std::vector<double> out(v.size() > lag ? v.size() - lag : 0);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = v[i + lag] - v[i];
  return out;
}

}  // namespace

ClockAlignment align_gyro_clocks(std::span<const ImuSample> reference, std::span<const ImuSample> other,
                                 std::int64_t guess_us, const ClockAlignmentConfig& config) {
  if (config.search_us <= 0 || config.step_us <= 0 || config.max_span_us <= config.step_us || config.change_us <= 0) {
    throw ConfigError("align_gyro_clocks: search_us, step_us, change_us and max_span_us must be > 0");
  }
  if (reference.size() < 2 || other.size() < 2) throw ConfigError("align_gyro_clocks: a gyro log is empty");
  // The reference's grid covers the overlap with `other` at the guess, trimmed by the search so
  // that every offset tried still overlaps.
  const std::int64_t lo = std::max(reference.front().t, other.front().t + guess_us + config.search_us);
  const std::int64_t hi =
      std::min({reference.back().t, other.back().t + guess_us - config.search_us, lo + config.max_span_us});
  const std::int64_t lags = config.search_us / config.step_us;
  if (hi - lo < 4 * config.search_us || hi - lo < 1000 * config.step_us) {
    throw ConfigError("align_gyro_clocks: the gyro logs overlap too little (" + std::to_string((hi - lo) / 1000) +
                      " ms) to find the clock offset within +-" + std::to_string(config.search_us / 1000) + " ms");
  }
  const auto n = static_cast<std::size_t>((hi - lo) / config.step_us);
  // The rate of change of |gyro|: its slow swings (a turn, a periodic manoeuvre) would give
  // broad, repeating peaks; its changes align sharply.
  const auto lag = static_cast<std::size_t>(std::max<std::int64_t>(1, config.change_us / config.step_us));
  const std::vector<double> ref = changes(rate_magnitude(reference, 0, lo, config.step_us, n + lag), lag);
  // `other` resampled over the reference's grid widened by the search.
  const std::vector<double> oth = changes(rate_magnitude(other, guess_us, lo - lags * config.step_us, config.step_us,
                                                         n + lag + 2 * static_cast<std::size_t>(lags)),
                                          lag);
  std::vector<double> score(2 * static_cast<std::size_t>(lags) + 1, -2.0);
  for (std::int64_t k = -lags; k <= lags; ++k) {
    // other shifted by +k steps: other(t - k step) against ref(t).
    double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0, m = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double a = ref[i], b = oth[i + static_cast<std::size_t>(lags - k)];
      if (std::isnan(a) || std::isnan(b)) continue;
      sa += a;
      sb += b;
      saa += a * a;
      sbb += b * b;
      sab += a * b;
      ++m;
    }
    if (m < 2) continue;
    const double cov = sab - sa * sb / m, va = saa - sa * sa / m, vb = sbb - sb * sb / m;
    score[static_cast<std::size_t>(k + lags)] = va > 0 && vb > 0 ? cov / std::sqrt(va * vb) : 0.0;
  }
  const auto best = static_cast<std::int64_t>(std::max_element(score.begin(), score.end()) - score.begin());
  ClockAlignment out;
  out.peak = score[static_cast<std::size_t>(best)];
  // The main peak's lobe runs down to the first minimum on each side (and at least
  // `peak_separation_us`); the next peak is the best score outside it.
  const auto size = static_cast<std::int64_t>(score.size());
  const std::int64_t apart = config.peak_separation_us / config.step_us;
  std::int64_t left = best, right = best;
  while (left > 0 &&
         (score[static_cast<std::size_t>(left - 1)] <= score[static_cast<std::size_t>(left)] || best - left < apart))
    --left;
  while (right + 1 < size &&
         (score[static_cast<std::size_t>(right + 1)] <= score[static_cast<std::size_t>(right)] || right - best < apart))
    ++right;
  out.next_peak = -1;
  for (std::int64_t i = 0; i < size; ++i) {
    if (i < left || i > right) out.next_peak = std::max(out.next_peak, score[static_cast<std::size_t>(i)]);
  }
  double frac = 0;
  if (best > 0 && best + 1 < static_cast<std::int64_t>(score.size())) {
    const double a = score[static_cast<std::size_t>(best - 1)], b = out.peak,
                 c = score[static_cast<std::size_t>(best + 1)];
    const double d = a - 2 * b + c;
    if (d < 0) frac = std::clamp(0.5 * (a - c) / d, -0.5, 0.5);
  }
  const double lag_steps = static_cast<double>(best - lags) + frac;
  out.offset_us = guess_us + std::llround(lag_steps * static_cast<double>(config.step_us));
  out.quality = out.next_peak > 0 ? out.peak / out.next_peak : (out.peak > 0 ? 1e9 : 0.0);
  out.ambiguous = !(out.peak >= config.min_peak) || !(out.quality >= config.min_peak_ratio);
  return out;
}

}  // namespace evalt
