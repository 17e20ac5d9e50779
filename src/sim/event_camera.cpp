#include "evalt/sim/event_camera.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/core/hal/intrin.hpp>

#include "evalt/core/enum_names.hpp"
#include "evalt/core/error.hpp"

#if defined(__GNUC__)
#define EVALT_PREFETCH(address) __builtin_prefetch(address)
#else
#define EVALT_PREFETCH(address) ((void)0)
#endif

namespace evalt::sim {

using cv::v_float32x4;

constexpr EnumName<Sensitivity> sensitivity_names[] = {
    {Sensitivity::very_low, "very-low"},   {Sensitivity::low, "low"},
    {Sensitivity::medium, "medium"},       {Sensitivity::high, "high"},
    {Sensitivity::very_high, "very-high"},
};

Sensitivity parse_sensitivity(std::string_view name) { return parse_enum(sensitivity_names, name, "sensitivity"); }

std::string_view to_string(Sensitivity s) noexcept { return enum_name(sensitivity_names, s); }

double contrast_threshold(Sensitivity s) noexcept {
  static constexpr int registers[] = {15, 12, 9, 5, 2};  // thesis table 5.1
  return 0.03 * registers[static_cast<int>(s)];
}

EventCamera::EventCamera(cv::Size resolution, Config config) : size_(resolution), config_(config) {
  const auto fail = [](const std::string& m) { throw ConfigError("EventCamera: " + m); };
  if (size_.width < 1 || size_.height < 1 || size_.width > 32767 || size_.height > 32767) fail("bad resolution");
  if (!(config_.contrast_on > 0) || !(config_.contrast_off > 0)) fail("contrast thresholds must be > 0");
  if (!(config_.threshold_mismatch >= 0 && config_.threshold_mismatch < 0.5)) fail("threshold_mismatch must be 0..0.5");
  if (config_.refractory_us < 0) fail("refractory_us must be >= 0");
  if (!(config_.lux > 0)) fail("lux must be > 0");
  if (!(config_.noise_rate_hz >= 0) || !(config_.cutoff_hz_at_1000_lux >= 0)) fail("rates must be >= 0");
  if (config_.efps < 0 || config_.efps > 1'000'000) fail("efps must be 0..1000000");
  readout_us_ = config_.efps > 0 ? 1e6 / config_.efps : 0.0;
  const auto n = static_cast<std::size_t>(size_.area());
  reference_.assign(n, 0);
  level_.assign(n, 0);
  previous_.assign(n, 0);
  threshold_on_.resize(n);
  threshold_off_.resize(n);
  std::mt19937_64 rng(config_.seed);
  std::normal_distribution<double> mismatch(1.0, config_.threshold_mismatch);
  for (std::size_t i = 0; i < n; ++i) {
    threshold_on_[i] = static_cast<float>(config_.contrast_on * std::max(0.2, mismatch(rng)));
    threshold_off_[i] = static_cast<float>(config_.contrast_off * std::max(0.2, mismatch(rng)));
  }
  constexpr auto never = std::numeric_limits<std::int64_t>::min();
  firing_.assign(n, Firing{never, never, never});
}

void EventCamera::reset(const cv::Mat& log_image, std::int64_t t_us) {
  CV_Assert(log_image.type() == CV_32F && log_image.size() == size_);
  // An ideal pixel's references stay on a lattice of thresholds from where they started. Started
  // at the first image, that lattice is the image itself, and until the ground has moved past
  // its texture's scale the events half-follow where it was (LK read 5-12 px of flow 17-35 %
  // short over a sparse meadow). A settled sensor's lattice comes from scenes long gone.
  std::mt19937_64 rng(config_.seed ^ 0x5E77ull);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (int y = 0; y < size_.height; ++y) {
    const float* row = log_image.ptr<float>(y);
    for (int x = 0; x < size_.width; ++x) {
      const auto i = static_cast<std::size_t>(y * size_.width + x);
      level_[i] = row[x];
      reference_[i] = row[x];
      if (config_.settled_start) {
        // Strictly inside (-off, on): no pixel fires before the scene moves.
        const float u = 0.001f + 0.998f * unit(rng);
        reference_[i] = row[x] + threshold_off_[i] - u * (threshold_on_[i] + threshold_off_[i]);
      }
    }
  }
  t_us_ = t_us;
}

bool EventCamera::emit(std::size_t i, std::int64_t t, bool on, Event& e) {
  Firing& firing = firing_[i];
  if (t < firing.refractory_until) return false;
  if (readout_us_ > 0) {
    // The synchronous readout reports the event at the end of its readout period.
    const auto slot = static_cast<std::int64_t>(std::ceil(static_cast<double>(t) / readout_us_));
    std::int64_t& last = on ? firing.last_slot_on : firing.last_slot_off;
    if (slot == last) return false;  // one event per pixel and polarity per readout
    last = slot;
    t = std::llround(static_cast<double>(slot) * readout_us_);
  }
  firing.refractory_until = t + config_.refractory_us;
  e.t = t;
  e.x = static_cast<std::uint16_t>(i % static_cast<std::size_t>(size_.width));
  e.y = static_cast<std::uint16_t>(i / static_cast<std::size_t>(size_.width));
  e.polarity = on ? 1 : 0;
  return true;
}

void EventCamera::cross_rows(const cv::Mat& log_image, cv::Range rows, std::int64_t t0, double dt_us, float follow,
                             int chunk) {
  EventBuffer& events = chunks_[static_cast<std::size_t>(chunk)];
  std::vector<int>& crossing = crossings_[static_cast<std::size_t>(chunk)];
  events.clear();
  Event e;
  for (int y = rows.start; y < rows.end; ++y) {
    const float* row = log_image.ptr<float>(y);
    const auto base = static_cast<std::size_t>(y) * static_cast<std::size_t>(size_.width);
    float* level = &level_[base];
    float* previous = &previous_[base];
    const float* ref = &reference_[base];
    const float* on = &threshold_on_[base];
    const float* off = &threshold_off_[base];
    // Most pixels cross nothing in a step: one cheap pass updates every level and finds the
    // few that do.
    crossing.clear();
    const auto crossed = [&](int x) {
      crossing.push_back(x);
      // Its firing state is read after the row's pass: on its way by then.
      EVALT_PREFETCH(&firing_[base + static_cast<std::size_t>(x)]);
    };
    int x = 0;
    const v_float32x4 follow4 = cv::v_setall_f32(follow);
    for (; x + 4 <= size_.width; x += 4) {
      const v_float32x4 l0 = cv::v_load(level + x), l1 = l0 + follow4 * (cv::v_load(row + x) - l0);
      cv::v_store(previous + x, l0);
      cv::v_store(level + x, l1);
      const v_float32x4 r = cv::v_load(ref + x);
      int mask = cv::v_signmask((l1 - r >= cv::v_load(on + x)) | (r - l1 >= cv::v_load(off + x)));
      for (; mask != 0; mask &= mask - 1) crossed(x + std::countr_zero(static_cast<unsigned>(mask)));
    }
    for (; x < size_.width; ++x) {
      const float l0 = level[x], l1 = l0 + follow * (row[x] - l0);
      previous[x] = l0;
      level[x] = l1;
      if (l1 - ref[x] >= on[x] || ref[x] - l1 >= off[x]) crossed(x);
    }
    for (const int x : crossing) {
      const std::size_t i = base + static_cast<std::size_t>(x);
      const float l0 = previous_[i], l1 = level_[i];
      const float span = l1 - l0;
      float& reference = reference_[i];
      // Crossings upward, then downward (a linear step can only go one way).
      while (l1 - reference >= threshold_on_[i]) {
        reference += threshold_on_[i];
        const double frac = span != 0 ? std::clamp((reference - l0) / span, 0.0f, 1.0f) : 1.0;
        const auto t = t0 + std::max<std::int64_t>(1, std::llround(frac * dt_us));
        if (emit(i, t, true, e)) events.push_back(e);
      }
      while (reference - l1 >= threshold_off_[i]) {
        reference -= threshold_off_[i];
        const double frac = span != 0 ? std::clamp((reference - l0) / span, 0.0f, 1.0f) : 1.0;
        const auto t = t0 + std::max<std::int64_t>(1, std::llround(frac * dt_us));
        if (emit(i, t, false, e)) events.push_back(e);
      }
    }
  }
}

void EventCamera::step(const cv::Mat& log_image, std::int64_t t_us, EventBuffer& out) {
  step(log_image, t_us, out, [](cv::Range) {});
}

void EventCamera::step(const cv::Mat& log_image, std::int64_t t_us, EventBuffer& out, const RowFill& fill) {
  CV_Assert(log_image.type() == CV_32F && log_image.size() == size_);
  if (t_us <= t_us_) throw ConfigError("EventCamera::step: time must increase");
  const std::int64_t t0 = t_us_;
  const double dt_us = static_cast<double>(t_us - t0);
  const double cutoff = config_.cutoff_hz_at_1000_lux * config_.lux / 1000.0;
  // First-order photoreceptor: the level follows the input with time constant 1 / (2 pi fc).
  const float follow =
      cutoff > 0 ? static_cast<float>(1.0 - std::exp(-dt_us * 1e-6 * 2 * std::numbers::pi * cutoff)) : 1.0f;

  const int chunks = (size_.height + chunk_rows - 1) / chunk_rows;
  chunks_.resize(static_cast<std::size_t>(chunks));
  crossings_.resize(static_cast<std::size_t>(chunks));
  // One pass over the chunks makes each one's rows and turns them into events while they are in
  // the cache: a single parallel region per image.
  cv::parallel_for_(cv::Range(0, chunks), [&](const cv::Range& r) {
    for (int c = r.start; c < r.end; ++c) {
      const cv::Range rows(c * chunk_rows, std::min(size_.height, (c + 1) * chunk_rows));
      fill(rows);
      cross_rows(log_image, rows, t0, dt_us, follow, c);
    }
  });

  const std::size_t first = out.size();
  for (const EventBuffer& c : chunks_) out.insert(out.end(), c.begin(), c.end());
  const std::size_t crossings = out.size() - first;

  // Background activity: a Poisson number of events at random pixels and times. One RNG per
  // step, seeded by the step's index: the same for any thread count.
  const double rate = config_.noise_rate_hz * 1000.0 / config_.lux * static_cast<double>(size_.area());
  if (rate > 0) {
    std::mt19937_64 rng(config_.seed * 0x9E3779B97F4A7C15ull + step_index_);
    std::poisson_distribution<long long> count(rate * dt_us * 1e-6);
    const long long n = count(rng);
    std::uniform_int_distribution<std::size_t> pixel(0, static_cast<std::size_t>(size_.area()) - 1);
    std::uniform_int_distribution<std::int64_t> when(1, t_us - t0);
    Event e;
    for (long long k = 0; k < n; ++k) {
      const std::size_t i = pixel(rng);
      const bool on = (rng() & 1) != 0;
      if (emit(i, t0 + when(rng), on, e)) out.push_back(e);
    }
  }
  order(out, first, first + crossings);
  t_us_ = t_us;
  ++step_index_;
}

void EventCamera::order(EventBuffer& out, std::size_t first, std::size_t noise) {
  // By time, then row, column and polarity. The crossings come row by row and each pixel's in
  // time, and a pixel crosses one way in a step, so two of them never share time, row and
  // column: ordered stably by time alone, they are in full order. A counting sort does that over
  // the step's few microseconds; the few noise events are sorted, and the two merged.
  const auto before = [](const Event& a, const Event& b) {
    if (a.t != b.t) return a.t < b.t;
    if (a.y != b.y) return a.y < b.y;
    if (a.x != b.x) return a.x < b.x;
    return a.polarity < b.polarity;
  };
  const auto begin = out.begin() + static_cast<std::ptrdiff_t>(first);
  const auto middle = out.begin() + static_cast<std::ptrdiff_t>(noise);
  const std::size_t n = noise - first;
  std::int64_t earliest = std::numeric_limits<std::int64_t>::max(), latest = std::numeric_limits<std::int64_t>::min();
  for (auto e = begin; e != middle; ++e) earliest = std::min(earliest, e->t), latest = std::max(latest, e->t);
  ordered_.resize(out.size() - first);
  if (n > 0 && latest - earliest < static_cast<std::int64_t>(4 * n + 65536)) {
    const auto slots = static_cast<std::size_t>(latest - earliest) + 1;
    at_time_.assign(slots + 1, 0);
    for (auto e = begin; e != middle; ++e) ++at_time_[static_cast<std::size_t>(e->t - earliest) + 1];
    for (std::size_t k = 1; k <= slots; ++k) at_time_[k] += at_time_[k - 1];
    for (auto e = begin; e != middle; ++e) ordered_[at_time_[static_cast<std::size_t>(e->t - earliest)]++] = *e;
  } else {
    std::copy(begin, middle, ordered_.begin());
    std::stable_sort(ordered_.begin(), ordered_.begin() + static_cast<std::ptrdiff_t>(n),
                     [](const Event& a, const Event& b) { return a.t < b.t; });
  }
  const auto noise_begin = ordered_.begin() + static_cast<std::ptrdiff_t>(n);
  std::copy(middle, out.end(), noise_begin);
  std::sort(noise_begin, ordered_.end(), before);
  std::merge(ordered_.begin(), noise_begin, noise_begin, ordered_.end(), begin, before);
}

}  // namespace evalt::sim
