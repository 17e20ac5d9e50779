#include "evalt/io/logs/clock_alignment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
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
  // Start at the last sample at or before t0: a window late in a long log need not walk it all.
  const auto after = std::upper_bound(log.begin(), log.end(), t0 - shift_us,
                                      [](std::int64_t t, const ImuSample& s) { return t < s.t; });
  std::size_t j = after == log.begin() ? 0 : static_cast<std::size_t>(after - log.begin()) - 1;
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

/// One correlation of `other` (shifted by `guess_us`) against `reference` on the grid
/// [lo, hi) of the reference's clock, over lags within `search_us`.
struct Correlation {
  std::int64_t offset_us = 0;
  double peak = 0, next_peak = -1;
  bool at_edge = false;  ///< the best lag is the last one tried: the peak may lie beyond
};

Correlation correlate(std::span<const ImuSample> reference, std::span<const ImuSample> other, std::int64_t guess_us,
                      const ClockAlignmentConfig& config, std::int64_t search_us, std::int64_t lo, std::int64_t hi) {
  const std::int64_t lags = search_us / config.step_us;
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
  Correlation out;
  out.peak = score[static_cast<std::size_t>(best)];
  const auto size = static_cast<std::int64_t>(score.size());
  out.at_edge = best == 0 || best + 1 == size;
  // The main peak's lobe runs down to the first minimum on each side (and at least
  // `peak_separation_us`); the next peak is the best score outside it.
  const std::int64_t apart = config.peak_separation_us / config.step_us;
  std::int64_t left = best, right = best;
  while (left > 0 &&
         (score[static_cast<std::size_t>(left - 1)] <= score[static_cast<std::size_t>(left)] || best - left < apart))
    --left;
  while (right + 1 < size &&
         (score[static_cast<std::size_t>(right + 1)] <= score[static_cast<std::size_t>(right)] || right - best < apart))
    ++right;
  for (std::int64_t i = 0; i < size; ++i) {
    if (i < left || i > right) out.next_peak = std::max(out.next_peak, score[static_cast<std::size_t>(i)]);
  }
  double frac = 0;
  if (!out.at_edge) {
    const double a = score[static_cast<std::size_t>(best - 1)], b = out.peak,
                 c = score[static_cast<std::size_t>(best + 1)];
    const double d = a - 2 * b + c;
    if (d < 0) frac = std::clamp(0.5 * (a - c) / d, -0.5, 0.5);
  }
  const double lag_steps = static_cast<double>(best - lags) + frac;
  out.offset_us = guess_us + std::llround(lag_steps * static_cast<double>(config.step_us));
  return out;
}

/// One window's offset, at its centre on `other`'s clock, both relative to the global result.
struct WindowOffset {
  double centre_us, offset_us;
};

/// Fits offset = a + b (centre - mean centre) through `windows`: a Theil-Sen line (the median
/// of the pairwise slopes, robust to a window fooled by a repeated manoeuvre, which a least
/// squares line through it would follow), then least squares through the windows near it.
/// Leaves `out`'s single offset, and says why in `drift_note`, unless the fit is sound: at
/// least 3 windows spanning `min_drift_span_us`, all within `max_drift_residual_us` of the
/// line, and a drift a crystal can have.
void fit_drift(std::vector<WindowOffset> windows, const ClockAlignmentConfig& config, ClockAlignment& out) {
  const auto span = [&] {
    const auto [lo, hi] = std::minmax_element(windows.begin(), windows.end(),
                                              [](const auto& a, const auto& b) { return a.centre_us < b.centre_us; });
    return windows.empty() ? 0.0 : hi->centre_us - lo->centre_us;
  };
  char note[200];
  if (windows.size() < 3 || span() < static_cast<double>(config.min_drift_span_us)) {
    std::snprintf(note, sizeof note, "%zu windows with a clear gyro correlation, spanning %.0f s: too few",
                  windows.size(), span() * 1e-6);
    out.drift_note = note;
    return;
  }
  std::vector<double> slopes;
  for (std::size_t i = 0; i < windows.size(); ++i) {
    for (std::size_t j = i + 1; j < windows.size(); ++j) {
      const double dx = windows[j].centre_us - windows[i].centre_us;
      if (dx != 0) slopes.push_back((windows[j].offset_us - windows[i].offset_us) / dx);
    }
  }
  std::nth_element(slopes.begin(), slopes.begin() + static_cast<std::ptrdiff_t>(slopes.size() / 2), slopes.end());
  const double robust_slope = slopes[slopes.size() / 2];
  std::vector<double> intercepts;
  for (const auto& w : windows) intercepts.push_back(w.offset_us - robust_slope * w.centre_us);
  std::nth_element(intercepts.begin(), intercepts.begin() + static_cast<std::ptrdiff_t>(intercepts.size() / 2),
                   intercepts.end());
  const double robust_intercept = intercepts[intercepts.size() / 2];
  const auto limit = static_cast<double>(config.max_drift_residual_us);
  std::erase_if(windows, [&](const WindowOffset& w) {
    return std::abs(w.offset_us - (robust_intercept + robust_slope * w.centre_us)) > limit;
  });
  if (windows.size() < 3 || span() < static_cast<double>(config.min_drift_span_us)) {
    out.drift_note = "the windows' offsets do not lie on a line";
    return;
  }
  double mx = 0, my = 0;
  for (const auto& w : windows) mx += w.centre_us, my += w.offset_us;
  mx /= static_cast<double>(windows.size());
  my /= static_cast<double>(windows.size());
  double sxx = 0, sxy = 0;
  for (const auto& w : windows) {
    sxx += (w.centre_us - mx) * (w.centre_us - mx);
    sxy += (w.centre_us - mx) * (w.offset_us - my);
  }
  const double slope = sxy / sxx;  // sxx > 0: the centres span min_drift_span_us > 0
  double worst = 0;
  for (const auto& w : windows) worst = std::max(worst, std::abs(w.offset_us - (my + slope * (w.centre_us - mx))));
  if (worst > limit) {
    std::snprintf(note, sizeof note, "a window lies %.0f us from the fitted line", worst);
    out.drift_note = note;
    return;
  }
  if (!(std::abs(slope) * 1e6 <= config.max_drift_ppm)) {
    std::snprintf(note, sizeof note, "the fit gives %.0f ppm, more than a clock drifts", slope * 1e6);
    out.drift_note = note;
    return;
  }
  out.anchor_us += std::llround(mx);
  out.offset_us += std::llround(my);
  out.drift_ppm = slope * 1e6;
  out.drift_windows = static_cast<int>(windows.size());
  out.residual_us = worst;
}

}  // namespace

ClockAlignment align_gyro_clocks(std::span<const ImuSample> reference, std::span<const ImuSample> other,
                                 std::int64_t guess_us, const ClockAlignmentConfig& config) {
  if (config.search_us <= 0 || config.step_us <= 0 || config.max_span_us <= config.step_us || config.change_us <= 0 ||
      config.drift_window_us <= 0 || config.drift_search_us <= 0 || config.max_drift_residual_us <= 0 ||
      !(config.max_drift_ppm > 0 && config.max_drift_ppm <= 1000)) {
    throw ConfigError(
        "align_gyro_clocks: search_us, step_us, change_us, max_span_us and the drift's window, search and residual "
        "must be > 0, max_drift_ppm in (0, 1000]");
  }
  if (reference.size() < 2 || other.size() < 2) throw ConfigError("align_gyro_clocks: a gyro log is empty");
  // The reference's grid covers the overlap with `other` at the guess, trimmed by the search so
  // that every offset tried still overlaps.
  const std::int64_t lo = std::max(reference.front().t, other.front().t + guess_us + config.search_us);
  const std::int64_t hi =
      std::min({reference.back().t, other.back().t + guess_us - config.search_us, lo + config.max_span_us});
  if (hi - lo < 4 * config.search_us || hi - lo < 1000 * config.step_us) {
    throw ConfigError("align_gyro_clocks: the gyro logs overlap too little (" + std::to_string((hi - lo) / 1000) +
                      " ms) to find the clock offset within +-" + std::to_string(config.search_us / 1000) + " ms");
  }
  const Correlation global = correlate(reference, other, guess_us, config, config.search_us, lo, hi);
  ClockAlignment out;
  out.offset_us = global.offset_us;
  out.anchor_us = lo + (hi - lo) / 2 - global.offset_us;
  out.peak = global.peak;
  out.next_peak = global.next_peak;
  out.quality = out.next_peak > 0 ? out.peak / out.next_peak : (out.peak > 0 ? 1e9 : 0.0);
  out.ambiguous = !(out.peak >= config.min_peak) || !(out.quality >= config.min_peak_ratio);
  if (out.ambiguous) return out;

  // The drift: windows along the whole overlap, each searched near its neighbour's offset
  // (a few ms apart at most: 100 ppm over 20 s is 2 ms).
  const std::int64_t first = std::max(reference.front().t, other.front().t + out.offset_us);
  const std::int64_t last = std::min(reference.back().t, other.back().t + out.offset_us);
  const std::int64_t count = (last - first) / config.drift_window_us;
  if (count < 3 || (count - 1) * config.drift_window_us < config.min_drift_span_us) {
    out.drift_note = "the flight is too short";
    return out;
  }
  std::vector<WindowOffset> windows;
  std::int64_t guess = out.offset_us;
  double rate = 0;  // the offset's change per us, from the last two windows
  for (std::int64_t i = 0; i < count; ++i) {
    const std::int64_t wlo =
        std::max(first + i * config.drift_window_us, other.front().t + guess + config.drift_search_us);
    const std::int64_t whi =
        std::min(first + (i + 1) * config.drift_window_us, other.back().t + guess - config.drift_search_us);
    if (whi - wlo < config.drift_window_us / 2 || whi - wlo < 1000 * config.step_us) continue;
    const Correlation w = correlate(reference, other, guess, config, config.drift_search_us, wlo, whi);
    if (w.at_edge || !(w.peak >= config.min_peak)) {
      // Across a window without a clear peak, the offset goes on drifting as it did.
      guess += std::llround(rate * static_cast<double>(config.drift_window_us));
      continue;
    }
    // Relative to the global result: absolute clock readings (1.6e15 us since 1970) summed
    // in doubles would lose the microseconds.
    const std::int64_t centre = wlo + (whi - wlo) / 2 - w.offset_us;
    windows.push_back({static_cast<double>(centre - out.anchor_us), static_cast<double>(w.offset_us - out.offset_us)});
    if (windows.size() >= 2) {
      const WindowOffset& a = windows[windows.size() - 2];
      const WindowOffset& b = windows.back();
      rate = b.centre_us > a.centre_us ? (b.offset_us - a.offset_us) / (b.centre_us - a.centre_us) : rate;
    }
    guess = w.offset_us;
  }
  fit_drift(std::move(windows), config, out);
  return out;
}

std::string clock_alignment_text(const ClockAlignment& a) {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "clock      offset %lld us (GPS time, then the gyros: correlation %.3f, %.2fx the next peak)\n",
                static_cast<long long>(a.offset_us), a.peak, a.quality);
  std::string text = buf;
  if (a.drift_windows > 0) {
    std::snprintf(buf, sizeof buf,
                  "clock      drift %+.2f ppm (the %s clock runs faster) from %d windows of the gyros (within "
                  "%.0f us of the line), the offset at log time %lld us\n",
                  a.drift_ppm, a.drift_ppm > 0 ? "camera's" : "autopilot's", a.drift_windows, a.residual_us,
                  static_cast<long long>(a.anchor_us));
  } else {
    std::snprintf(buf, sizeof buf, "clock      drift not estimated: %s\n", a.drift_note.c_str());
  }
  return text + buf;
}

}  // namespace evalt
