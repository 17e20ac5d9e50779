#pragma once
// The RAW reader's EVT 2.0 and EVT 2.1 decoders. They share `Evt3Decoder`'s contract (see
// evt3_decoder.hpp): state kept between calls, words split between calls decode the same,
// events before the first time-high word skipped and counted.

#include <array>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>

#include "evalt/io/events/evt3_decoder.hpp"

namespace evalt::prophesee {

/// Splits `bytes` into whole little-endian words of `WordBytes`, completing the word left
/// unfinished by the previous call first; hands each to `word(bytes_of_word, file_offset)`.
template <int WordBytes, class WordFn>
void for_each_word(std::span<const std::uint8_t> bytes, std::array<std::uint8_t, 8>& pending, int& pending_bytes,
                   std::int64_t& offset, WordFn&& word) {
  std::size_t i = 0;
  if (pending_bytes != 0) {
    const std::size_t take = std::min<std::size_t>(WordBytes - pending_bytes, bytes.size());
    std::memcpy(pending.data() + pending_bytes, bytes.data(), take);
    pending_bytes += static_cast<int>(take);
    i = take;
    if (pending_bytes < WordBytes) return;
    pending_bytes = 0;
    word(pending.data(), offset);
    offset += WordBytes;
  }
  const std::uint8_t* p = bytes.data();
  for (; i + WordBytes <= bytes.size(); i += WordBytes) {
    word(p + i, offset);
    offset += WordBytes;
  }
  if (i < bytes.size()) {
    pending_bytes = static_cast<int>(bytes.size() - i);
    std::memcpy(pending.data(), p + i, static_cast<std::size_t>(pending_bytes));
  }
}

inline std::uint32_t load_le32(const std::uint8_t* p) noexcept {
  return std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) | (std::uint32_t{p[2]} << 16) | (std::uint32_t{p[3]} << 24);
}

/// EVT 2.0: 32-bit words. CD_OFF/CD_ON carry x (11 bits), y (11 bits) and the 6 low bits of
/// the time; EVT_TIME_HIGH the 28 bits above them. The 34-bit time wraps every 4.8 hours.
class Evt2Decoder final {
public:
  static constexpr int word_bytes = 4;
  static constexpr int max_events_per_word = 1;

  Evt2Decoder(std::string source, EvtDecoderConfig config, std::int64_t first_byte_offset = 0);
  void decode(std::span<const std::uint8_t> bytes, EventBuffer& appended_to);
  void reset();
  const EvtDecoderCounts& counts() const noexcept { return counts_; }
  bool has_partial_word() const noexcept { return pending_bytes_ != 0; }

private:
  void decode_word(std::uint32_t w, std::int64_t offset, EventBuffer& out);

  EvtStreamChecks checks_;
  std::int64_t first_byte_offset_, offset_;
  EvtDecoderCounts counts_;
  std::array<std::uint8_t, 8> pending_{};
  int pending_bytes_ = 0;
  bool have_time_ = false;
  std::uint32_t time_high_ = 0;
  std::int64_t time_base_ = 0;  ///< unwrapped time with the low 6 bits zero, microseconds
};

/// EVT 2.1: 64-bit words. EVT_NEG/EVT_POS carry a row y, a column x and a 32-bit mask of the
/// pixels x .. x + 31 that fired, with the 6 low time bits; EVT_TIME_HIGH as in EVT 2.0. Whole
/// 64-bit little-endian words (GenX320, and Metavision's `EVT21`), or, with `legacy_halves`,
/// the upper 32 bits first and then the lower, each little-endian (IMX636; `endianness=legacy`).
class Evt21Decoder final {
public:
  static constexpr int word_bytes = 8;
  static constexpr int max_events_per_word = 32;

  Evt21Decoder(std::string source, EvtDecoderConfig config, bool legacy_halves, std::int64_t first_byte_offset = 0);
  void decode(std::span<const std::uint8_t> bytes, EventBuffer& appended_to);
  void reset();
  const EvtDecoderCounts& counts() const noexcept { return counts_; }
  bool has_partial_word() const noexcept { return pending_bytes_ != 0; }

private:
  void decode_word(std::uint64_t w, std::int64_t offset, EventBuffer& out);

  EvtStreamChecks checks_;
  bool legacy_halves_;
  std::int64_t first_byte_offset_, offset_;
  EvtDecoderCounts counts_;
  std::array<std::uint8_t, 8> pending_{};
  int pending_bytes_ = 0;
  bool have_time_ = false;
  std::uint32_t time_high_ = 0;
  std::int64_t time_base_ = 0;
};

}  // namespace evalt::prophesee
