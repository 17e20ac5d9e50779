#include "evt2_decoder.hpp"

#include <bit>
#include <utility>

namespace evalt::prophesee {

namespace {

// The word types shared by EVT 2.0 and 2.1 (the top 4 bits).
enum : unsigned { cd_off = 0x0, cd_on = 0x1, time_high = 0x8, ext_trigger = 0xA };

constexpr std::uint32_t time_high_range = 1u << 28;
constexpr std::int64_t time_period_us = std::int64_t{1} << 34;

// The unwrapped time base after a time-high word of value `high` (28 bits). A fall by more than
// half the range is the counter wrapping; a smaller one is time going back, which the event
// checks judge.
std::int64_t next_time_base(bool& have_time, std::uint32_t& last_high, std::uint32_t high, std::int64_t base,
                            std::int64_t& wraps) {
  std::int64_t period_start = base & ~(time_period_us - 1);
  if (have_time && high < last_high && last_high - high > time_high_range / 2) {
    period_start += time_period_us;
    ++wraps;
  }
  have_time = true;
  last_high = high;
  return period_start | (std::int64_t{high} << 6);
}

}  // namespace

Evt2Decoder::Evt2Decoder(std::string source, EvtDecoderConfig config, std::int64_t first_byte_offset)
    : checks_(std::move(source), config), first_byte_offset_(first_byte_offset), offset_(first_byte_offset) {}

void Evt2Decoder::reset() {
  checks_.reset();
  offset_ = first_byte_offset_;
  counts_ = {};
  pending_bytes_ = 0;
  have_time_ = false;
  time_high_ = 0;
  time_base_ = 0;
}

inline void Evt2Decoder::decode_word(std::uint32_t w, std::int64_t offset, EventBuffer& out) {
  switch (w >> 28) {
    case cd_off:
    case cd_on: {
      if (!have_time_) [[unlikely]] {
        ++counts_.skipped_words;
        break;
      }
      const std::uint32_t x = (w >> 11) & 0x7FFu, y = w & 0x7FFu;
      checks_.check_pixels(x, y, offset);
      const std::int64_t t = checks_.stamp(time_base_ | ((w >> 22) & 0x3Fu), offset);
      out.push_back(
          {t, static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y), static_cast<std::uint8_t>(w >> 28)});
      break;
    }
    case time_high:
      time_base_ = next_time_base(have_time_, time_high_, w & 0x0FFFFFFFu, time_base_, counts_.time_wraps);
      break;
    case ext_trigger:
      ++counts_.triggers;
      break;
    default:  // OTHERS, CONTINUED and the reserved types
      ++counts_.skipped_words;
      break;
  }
}

void Evt2Decoder::decode(std::span<const std::uint8_t> bytes, EventBuffer& appended_to) {
  const std::size_t before = appended_to.size();
  try {
    for_each_word<word_bytes>(bytes, pending_, pending_bytes_, offset_, [&](const std::uint8_t* p, std::int64_t at) {
      decode_word(load_le32(p), at, appended_to);
    });
  } catch (...) {
    checks_.finish(counts_, appended_to, before);
    throw;
  }
  checks_.finish(counts_, appended_to, before);
}

Evt21Decoder::Evt21Decoder(std::string source, EvtDecoderConfig config, bool legacy_halves,
                           std::int64_t first_byte_offset)
    : checks_(std::move(source), config),
      legacy_halves_(legacy_halves),
      first_byte_offset_(first_byte_offset),
      offset_(first_byte_offset) {}

void Evt21Decoder::reset() {
  checks_.reset();
  offset_ = first_byte_offset_;
  counts_ = {};
  pending_bytes_ = 0;
  have_time_ = false;
  time_high_ = 0;
  time_base_ = 0;
}

inline void Evt21Decoder::decode_word(std::uint64_t w, std::int64_t offset, EventBuffer& out) {
  switch (w >> 60) {
    case cd_off:
    case cd_on: {
      if (!have_time_) [[unlikely]] {
        ++counts_.skipped_words;
        break;
      }
      auto mask = static_cast<std::uint32_t>(w);
      if (mask == 0) break;
      const auto x = static_cast<std::uint32_t>(w >> 43) & 0x7FFu, y = static_cast<std::uint32_t>(w >> 32) & 0x7FFu;
      checks_.check_pixels(x + static_cast<std::uint32_t>(std::bit_width(mask)) - 1, y, offset);
      const std::int64_t t = checks_.stamp(time_base_ | static_cast<std::int64_t>((w >> 54) & 0x3Fu), offset);
      const auto p = static_cast<std::uint8_t>(w >> 60);
      do {
        out.push_back({t, static_cast<std::uint16_t>(x + static_cast<std::uint32_t>(std::countr_zero(mask))),
                       static_cast<std::uint16_t>(y), p});
        mask &= mask - 1;
      } while (mask != 0);
      break;
    }
    case time_high:
      time_base_ = next_time_base(have_time_, time_high_, static_cast<std::uint32_t>(w >> 32) & 0x0FFFFFFFu, time_base_,
                                  counts_.time_wraps);
      break;
    case ext_trigger:
      ++counts_.triggers;
      break;
    default:
      ++counts_.skipped_words;
      break;
  }
}

void Evt21Decoder::decode(std::span<const std::uint8_t> bytes, EventBuffer& appended_to) {
  const std::size_t before = appended_to.size();
  try {
    for_each_word<word_bytes>(bytes, pending_, pending_bytes_, offset_, [&](const std::uint8_t* p, std::int64_t at) {
      const std::uint64_t first = load_le32(p), second = load_le32(p + 4);
      decode_word(legacy_halves_ ? (first << 32) | second : (second << 32) | first, at, appended_to);
    });
  } catch (...) {
    checks_.finish(counts_, appended_to, before);
    throw;
  }
  checks_.finish(counts_, appended_to, before);
}

}  // namespace evalt::prophesee
