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
    for (int x = 0; x < r.width; ++x)
      block_of_x_[static_cast<std::size_t>(x)] = static_cast<std::uint16_t>(x / b.width);
    for (int y = 0; y < r.height; ++y)
      block_of_y_[static_cast<std::size_t>(y)] = static_cast<std::uint16_t>(y / b.height);
    block_counts_.assign(static_cast<std::size_t>(grid_cols_) * static_cast<std::size_t>(grid_rows), 0);
  }
}

void Slicer::set_window_us(std::int64_t window_us) {
  if (window_us < 1 || window_us > max_window_us) {
    throw ConfigError("Slicer: window must be 1 us .. 10 s, got " + std::to_string(window_us) + " us");
  }
  window_us_ = window_us;
}

/// push's consumer: a slice inside one batch is handed out as a view of it; only one that
/// spans batches is gathered into pending_.
class Slicer::Gather {
public:
  Gather(Slicer& slicer, Sink& on_slice) : slicer_(slicer), on_slice_(on_slice) {}

  void part(EventView events) {
    if (held_.empty() && slicer_.pending_.empty()) {
      held_ = events;
      return;
    }
    keep();
    slicer_.pending_.insert(slicer_.pending_.end(), events.begin(), events.end());
  }

  void end(const SliceEnd& e) {
    Slice slice;
    slice.t_begin = e.t_begin;
    slice.t_end = e.t_end;
    slice.index = e.index;
    slice.events = slicer_.pending_.empty() ? held_ : EventView(slicer_.pending_);
    on_slice_(slice);
    slicer_.pending_.clear();
    held_ = {};
  }

  /// Copies the view of the slice in progress before its batch goes away.
  void keep() {
    if (held_.empty()) return;
    slicer_.pending_.insert(slicer_.pending_.end(), held_.begin(), held_.end());
    held_ = {};
  }

private:
  Slicer& slicer_;
  Sink& on_slice_;
  EventView held_;
};

/// push_parts' consumer: everything straight through.
class Slicer::Forward {
public:
  Forward(PartSink& on_part, EndSink& on_end) : on_part_(on_part), on_end_(on_end) {}
  void part(EventView events) { on_part_(events); }
  void end(const SliceEnd& e) { on_end_(e); }
  void keep() {}

private:
  PartSink& on_part_;
  EndSink& on_end_;
};

void Slicer::check_order(EventView batch) {
  if (batch.front().t < last_t_) {
    throw InputError("event stream", "timestamp " + std::to_string(batch.front().t) +
                                         " us is earlier than the previous event's " + std::to_string(last_t_) +
                                         " us: events must be ordered by time");
  }
  assert(std::is_sorted(batch.begin(), batch.end(), [](const Event& a, const Event& b) { return a.t < b.t; }));
  last_t_ = batch.back().t;
}

template <class Out>
void Slicer::dispatch(EventView batch, Out& out) {
  if (batch.empty()) return;
  check_order(batch);
  switch (config_.mode) {
    case Mode::time_window:
      push_time(batch, out);
      break;
    case Mode::event_count:
      push_count(batch, out);
      break;
    case Mode::area_count:
      push_area(batch, out);
      break;
  }
  out.keep();
}

void Slicer::push(EventView batch, Sink on_slice) {
  Gather out(*this, on_slice);
  dispatch(batch, out);
}

void Slicer::push_parts(EventView batch, PartSink on_part, EndSink on_end) {
  Forward out(on_part, on_end);
  dispatch(batch, out);
}

template <class Out>
void Slicer::part(EventView events, Out& out) {
  if (events.empty()) return;
  if (in_progress_ == 0) first_t_ = events.front().t;
  in_progress_ += events.size();
  out.part(events);
}

template <class Out>
void Slicer::end(std::int64_t t_begin, std::int64_t t_end, Out& out) {
  const SliceEnd e{t_begin, t_end, index_++, in_progress_};
  in_progress_ = 0;
  out.end(e);
}

template <class Out>
void Slicer::push_time(EventView batch, Out& out) {
  if (!started_) {
    t_begin_ = config_.start_time_us.value_or(batch.front().t);
    t_end_ = t_begin_ + window_us_;
    started_ = true;
  }
  // Only possible before the first window begins (start_time_us in the future).
  std::size_t pos =
      static_cast<std::size_t>(std::lower_bound(batch.begin(), batch.end(), t_begin_, earlier) - batch.begin());
  dropped_ += static_cast<std::int64_t>(pos);
  const std::size_t n = batch.size();
  while (pos < n) {
    const std::size_t cut = static_cast<std::size_t>(
        std::lower_bound(batch.begin() + static_cast<std::ptrdiff_t>(pos), batch.end(), t_end_, earlier) -
        batch.begin());
    part(batch.subspan(pos, cut - pos), out);
    if (cut == n) return;
    end(t_begin_, t_end_, out);
    pos = cut;
    t_begin_ = t_end_;
    // A clock jump must not flood the pipeline with millions of empty windows.
    const std::int64_t next_t = batch[pos].t;
    if ((next_t - t_begin_) / window_us_ > config_.max_empty_slices) {
      end(t_begin_, next_t, out);
      t_begin_ = next_t;
    }
    t_end_ = t_begin_ + window_us_;
  }
}

template <class Out>
void Slicer::push_count(EventView batch, Out& out) {
  std::size_t pos = 0;
  const std::size_t n = batch.size();
  while (pos < n) {
    const std::size_t need = config_.event_count - in_progress_;
    if (n - pos < need) {
      part(batch.subspan(pos), out);
      return;
    }
    part(batch.subspan(pos, need), out);
    const std::int64_t t_first = first_t_;
    end(t_first, batch[pos + need - 1].t + 1, out);
    pos += need;
  }
}

template <class Out>
void Slicer::push_area(EventView batch, Out& out) {
  const auto width = static_cast<unsigned>(config_.resolution.width);
  const auto height = static_cast<unsigned>(config_.resolution.height);
  const std::int32_t trigger = config_.block_trigger;
  std::size_t pos = 0;
  const std::size_t n = batch.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Event& e = batch[i];
    if (e.x >= width || e.y >= height) {
      throw InputError("event stream", "event (" + std::to_string(e.x) + ", " + std::to_string(e.y) + ") at t " +
                                           std::to_string(e.t) + " us is outside the " + size_text(config_.resolution) +
                                           " sensor");
    }
    const std::size_t block =
        static_cast<std::size_t>(block_of_y_[e.y]) * static_cast<std::size_t>(grid_cols_) + block_of_x_[e.x];
    if (++block_counts_[block] >= trigger) {
      part(batch.subspan(pos, i + 1 - pos), out);
      end(first_t_, e.t + 1, out);
      std::fill(block_counts_.begin(), block_counts_.end(), 0);
      pos = i + 1;
    }
  }
  part(batch.subspan(pos), out);
}

template <class Out>
void Slicer::flush_to(Out& out) {
  if (in_progress_ == 0) return;
  if (config_.mode == Mode::time_window) {
    end(t_begin_, t_end_, out);
    t_begin_ = t_end_;
    t_end_ = t_begin_ + window_us_;
  } else {
    end(first_t_, last_t_ + 1, out);
    if (config_.mode == Mode::area_count) std::fill(block_counts_.begin(), block_counts_.end(), 0);
  }
}

void Slicer::flush(Sink on_slice) {
  Gather out(*this, on_slice);
  flush_to(out);
}

void Slicer::flush_parts(EndSink on_end) {
  const auto ignore = [](EventView) {};
  PartSink none = ignore;
  Forward out(none, on_end);
  flush_to(out);
}

}  // namespace evalt
