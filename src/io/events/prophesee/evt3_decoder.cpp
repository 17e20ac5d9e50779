#include "evalt/io/events/evt3_decoder.hpp"

#include <bit>
#include <utility>

#include "evalt/core/error.hpp"

namespace evalt {

EvtStreamChecks::EvtStreamChecks(std::string source, const EvtDecoderConfig& config) : source_(std::move(source)) {
  const cv::Size r = config.resolution;
  if (r.width < 1 || r.height < 1 || r.width > 65535 || r.height > 65535)
    throw ConfigError("EVT decoder: resolution must be 1 .. 65535 pixels each way, got " + std::to_string(r.width) +
                      "x" + std::to_string(r.height));
  if (config.reorder_tolerance_us < 0)
    throw ConfigError("EVT decoder: reorder_tolerance_us must be >= 0, got " +
                      std::to_string(config.reorder_tolerance_us));
  width_ = static_cast<std::uint32_t>(r.width);
  height_ = static_cast<std::uint32_t>(r.height);
  tolerance_us_ = config.reorder_tolerance_us;
}

std::int64_t EvtStreamChecks::stamp_behind(std::int64_t t, std::int64_t offset) {
  const std::uint64_t behind = time_behind(latest_, t);
  if (behind > static_cast<std::uint64_t>(tolerance_us_))
    fail(offset, "event time " + std::to_string(t) + " us goes back " + std::to_string(behind) + " us");
  ++reordered_;
  return latest_;
}

void EvtStreamChecks::throw_outside(std::uint32_t x, std::uint32_t y, std::int64_t offset) const {
  fail(offset, "event (" + std::to_string(x) + ", " + std::to_string(y) + ") outside the " + std::to_string(width_) +
                   "x" + std::to_string(height_) + " sensor");
}

void EvtStreamChecks::fail(std::int64_t offset, const std::string& message) const {
  throw InputError(source_, InputError::Unit::byte, offset, message);
}

void EvtStreamChecks::finish(EvtDecoderCounts& counts, const EventBuffer& appended_to, std::size_t before) const {
  const std::size_t added = appended_to.size() - before;
  if (added == 0) return;
  counts.events += static_cast<std::int64_t>(added);
  if (counts.t_first < 0) counts.t_first = appended_to[before].t;
  counts.t_last = appended_to.back().t;
  counts.reordered = reordered_;
}

Evt3Decoder::Evt3Decoder(std::string source, Config config, std::int64_t first_byte_offset)
    : checks_(std::move(source), config), first_byte_offset_(first_byte_offset), offset_(first_byte_offset) {}

void Evt3Decoder::reset() {
  checks_.reset();
  offset_ = first_byte_offset_;
  counts_ = {};
  pending_bytes_ = 0;
  y_ = base_x_ = 0;
  base_polarity_ = 0;
  have_y_ = have_base_ = have_time_ = false;
  time_high_ = time_low_ = 0;
  time_ = 0;
}

namespace {

// The word types of EVT 3.0 (the top 4 bits).
enum : unsigned {
  addr_y = 0x0,
  addr_x = 0x2,
  vect_base_x = 0x3,
  vect_12 = 0x4,
  vect_8 = 0x5,
  time_low = 0x6,
  time_high = 0x8,
  ext_trigger = 0xA,
};

constexpr std::uint32_t time_high_range = 1u << 12;
constexpr std::int64_t time_period_us = std::int64_t{1} << 24;

}  // namespace

inline void Evt3Decoder::decode_word(std::uint16_t w, std::int64_t offset, EventBuffer& out) {
  switch (w >> 12) {
    case addr_y:
      y_ = w & 0x7FFu;
      have_y_ = true;
      break;
    case addr_x: {
      if (!have_time_ || !have_y_) [[unlikely]] {
        ++counts_.skipped_words;
        break;
      }
      const std::uint32_t x = w & 0x7FFu;
      checks_.check_pixels(x, y_, offset);
      out.push_back({checks_.stamp(time_, offset), static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y_),
                     static_cast<std::uint8_t>((w >> 11) & 1u)});
      break;
    }
    case vect_base_x:
      base_x_ = w & 0x7FFu;
      base_polarity_ = static_cast<std::uint8_t>((w >> 11) & 1u);
      have_base_ = true;
      break;
    case vect_12:
    case vect_8: {
      const bool twelve = (w >> 12) == vect_12;
      std::uint32_t mask = twelve ? (w & 0xFFFu) : (w & 0xFFu);
      const std::uint32_t base = base_x_;
      base_x_ += twelve ? 12 : 8;  // the next vector continues where this one ends
      if (!have_time_ || !have_y_ || !have_base_) [[unlikely]] {
        ++counts_.skipped_words;
        break;
      }
      if (mask == 0) break;
      checks_.check_pixels(base + static_cast<std::uint32_t>(std::bit_width(mask)) - 1, y_, offset);
      const std::int64_t t = checks_.stamp(time_, offset);
      const auto y = static_cast<std::uint16_t>(y_);
      do {
        const auto x = static_cast<std::uint16_t>(base + static_cast<std::uint32_t>(std::countr_zero(mask)));
        out.push_back({t, x, y, base_polarity_});
        mask &= mask - 1;
      } while (mask != 0);
      break;
    }
    case time_low:
      time_low_ = w & 0xFFFu;
      time_ = (time_ & ~std::int64_t{0xFFF}) | time_low_;
      break;
    case time_high: {
      const std::uint32_t high = w & 0xFFFu;
      // A fall by more than half the range is the counter wrapping; a smaller one is time
      // going back, which the event checks judge.
      if (have_time_ && high < time_high_ && time_high_ - high > time_high_range / 2) {
        time_ += time_period_us;
        ++counts_.time_wraps;
      }
      time_high_ = high;
      have_time_ = true;
      time_ = (time_ & ~(time_period_us - 1)) | (std::int64_t{high} << 12) | time_low_;
      break;
    }
    case ext_trigger:
      ++counts_.triggers;
      break;
    default:  // OTHERS, CONTINUED_4, CONTINUED_12 and the reserved types
      ++counts_.skipped_words;
      break;
  }
}

void Evt3Decoder::decode(std::span<const std::uint8_t> bytes, EventBuffer& appended_to) {
  const std::size_t before = appended_to.size();
  std::size_t i = 0;
  try {
    if (pending_bytes_ != 0 && !bytes.empty()) {
      const auto w = static_cast<std::uint16_t>(pending_ | (bytes[0] << 8));
      pending_bytes_ = 0;
      i = 1;
      decode_word(w, offset_, appended_to);
      offset_ += word_bytes;
    }
    const std::uint8_t* p = bytes.data();
    for (; i + 2 <= bytes.size(); i += 2) {
      decode_word(static_cast<std::uint16_t>(p[i] | (p[i + 1] << 8)), offset_, appended_to);
      offset_ += word_bytes;
    }
    if (i < bytes.size()) {
      pending_ = bytes[i];
      pending_bytes_ = 1;
    }
  } catch (...) {
    checks_.finish(counts_, appended_to, before);
    throw;
  }
  checks_.finish(counts_, appended_to, before);
}

}  // namespace evalt
