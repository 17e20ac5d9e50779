#include "evalt/slicing/slicer.hpp"

#include <algorithm>
#include <cassert>
#include <limits>
#include <string>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

constexpr std::int64_t max_window_us = 10'000'000;

bool earlier(const Event& e, std::int64_t t) noexcept { return e.t < t; }

std::string size_text(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

}  // namespace

Slicer::Slicer(Config config)
    : config_(config), window_us_(config.window_us), last_t_(std::numeric_limits<std::int64_t>::min()) {
  set_window_us(config.window_us);
  if (config_.max_empty_slices < 1) {
    throw ConfigError("Slicer: max_empty_slices must be >= 1, got " + std::to_string(config_.max_empty_slices));
  }
  if (config_.mode == Mode::event_count && config_.event_count < 1) {
    throw ConfigError("Slicer: event_count must be >= 1, got 0");
  }
  if (config_.mode == Mode::area_count) {
    const cv::Size r = config_.resolution, b = config_.block;
    if (r.width < 1 || r.height < 1 || r.width > 65536 || r.height > 65536) {
      throw ConfigError("Slicer: resolution must be 1..65536 on each side, got " + size_text(r));
    }
    if (b.width < 1 || b.height < 1 || b.width > r.width || b.height > r.height) {
      throw ConfigError("Slicer: block must be 1 pixel up to the resolution, got " + size_text(b));
    }
    if (config_.block_trigger < 1) {
      throw ConfigError("Slicer: block_trigger must be >= 1, got " + std::to_string(config_.block_trigger));
    }
    grid_cols_ = (r.width + b.width - 1) / b.width;
    const int grid_rows = (r.height + b.height - 1) / b.height;
    // Lookup tables replace two integer divisions per event.
    block_of_x_.resize(static_cast<std::size_t>(r.width));
    block_of_y_.resize(static_cast<std::size_t>(r.height));
    for (int x = 0; x < r.width; ++x) block_of_x_[static_cast<std::size_t>(x)] = static_cast<std::uint16_t>(x / b.width);
    for (int y = 0; y < r.height; ++y) block_of_y_[static_cast<std::size_t>(y)] = static_cast<std::uint16_t>(y / b.height);
    block_counts_.assign(static_cast<std::size_t>(grid_cols_) * static_cast<std::size_t>(grid_rows), 0);
  }
}

void Slicer::set_window_us(std::int64_t window_us) {
  if (window_us < 1 || window_us > max_window_us) {
    throw ConfigError("Slicer: window must be 1 us .. 10 s, got " + std::to_string(window_us) + " us");
  }
  window_us_ = window_us;
}

void Slicer::push(EventView batch, Sink on_slice) {
  if (batch.empty()) return;
  if (batch.front().t < last_t_) {
    throw InputError("event stream", "timestamp " + std::to_string(batch.front().t) +
                                         " us is earlier than the previous event's " + std::to_string(last_t_) +
                                         " us: events must be ordered by time");
  }
  assert(std::is_sorted(batch.begin(), batch.end(), [](const Event& a, const Event& b) { return a.t < b.t; }));
  last_t_ = batch.back().t;
  switch (config_.mode) {
    case Mode::time_window:
      push_time(batch, on_slice);
      break;
    case Mode::event_count:
      push_count(batch, on_slice);
      break;
    case Mode::area_count:
      push_area(batch, on_slice);
      break;
  }
}

void Slicer::emit(EventView part, std::int64_t t_begin, std::int64_t t_end, Sink& on_slice) {
  Slice slice;
  slice.t_begin = t_begin;
  slice.t_end = t_end;
  slice.index = index_++;
  if (pending_.empty()) {
    slice.events = part;
    on_slice(slice);
  } else {
    pending_.insert(pending_.end(), part.begin(), part.end());
    slice.events = pending_;
    on_slice(slice);
    pending_.clear();
  }
}

void Slicer::push_time(EventView batch, Sink& on_slice) {
  if (!started_) {
    t_begin_ = config_.start_time_us.value_or(batch.front().t);
    t_end_ = t_begin_ + window_us_;
    started_ = true;
  }
  // Only possible before the first window begins (start_time_us in the future).
  std::size_t pos = static_cast<std::size_t>(
      std::lower_bound(batch.begin(), batch.end(), t_begin_, earlier) - batch.begin());
  dropped_ += static_cast<std::int64_t>(pos);
  const std::size_t n = batch.size();
  while (pos < n) {
    const std::size_t cut = static_cast<std::size_t>(
        std::lower_bound(batch.begin() + static_cast<std::ptrdiff_t>(pos), batch.end(), t_end_, earlier) -
        batch.begin());
    if (cut == n) {
      pending_.insert(pending_.end(), batch.begin() + static_cast<std::ptrdiff_t>(pos), batch.end());
      return;
    }
    emit(batch.subspan(pos, cut - pos), t_begin_, t_end_, on_slice);
    pos = cut;
    t_begin_ = t_end_;
    // A clock jump must not flood the pipeline with millions of empty windows.
    const std::int64_t next_t = batch[pos].t;
    if ((next_t - t_begin_) / window_us_ > config_.max_empty_slices) {
      emit({}, t_begin_, next_t, on_slice);
      t_begin_ = next_t;
    }
    t_end_ = t_begin_ + window_us_;
  }
}

void Slicer::push_count(EventView batch, Sink& on_slice) {
  std::size_t pos = 0;
  const std::size_t n = batch.size();
  while (pos < n) {
    const std::size_t need = config_.event_count - pending_.size();
    if (n - pos < need) {
      pending_.insert(pending_.end(), batch.begin() + static_cast<std::ptrdiff_t>(pos), batch.end());
      return;
    }
    const std::int64_t t_first = pending_.empty() ? batch[pos].t : pending_.front().t;
    const std::int64_t t_last = batch[pos + need - 1].t;
    emit(batch.subspan(pos, need), t_first, t_last + 1, on_slice);
    pos += need;
  }
}

void Slicer::push_area(EventView batch, Sink& on_slice) {
  const auto width = static_cast<unsigned>(config_.resolution.width);
  const auto height = static_cast<unsigned>(config_.resolution.height);
  const std::int32_t trigger = config_.block_trigger;
  std::size_t pos = 0;
  const std::size_t n = batch.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Event& e = batch[i];
    if (e.x >= width || e.y >= height) {
      throw InputError("event stream", "event (" + std::to_string(e.x) + ", " + std::to_string(e.y) + ") at t " +
                                           std::to_string(e.t) + " us is outside the " +
                                           size_text(config_.resolution) + " sensor");
    }
    const std::size_t block = static_cast<std::size_t>(block_of_y_[e.y]) * static_cast<std::size_t>(grid_cols_) +
                              block_of_x_[e.x];
    if (++block_counts_[block] >= trigger) {
      const std::int64_t t_first = pending_.empty() ? batch[pos].t : pending_.front().t;
      emit(batch.subspan(pos, i + 1 - pos), t_first, e.t + 1, on_slice);
      std::fill(block_counts_.begin(), block_counts_.end(), 0);
      pos = i + 1;
    }
  }
  pending_.insert(pending_.end(), batch.begin() + static_cast<std::ptrdiff_t>(pos), batch.end());
}

void Slicer::flush(Sink on_slice) {
  if (pending_.empty()) return;
  if (config_.mode == Mode::time_window) {
    emit({}, t_begin_, t_end_, on_slice);
    t_begin_ = t_end_;
    t_end_ = t_begin_ + window_us_;
  } else {
    emit({}, pending_.front().t, pending_.back().t + 1, on_slice);
    if (config_.mode == Mode::area_count) std::fill(block_counts_.begin(), block_counts_.end(), 0);
  }
}

}  // namespace evalt
