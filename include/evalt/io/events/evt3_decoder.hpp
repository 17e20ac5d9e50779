#pragma once
/// @file
/// Prophesee's EVT 3.0 event encoding, decoded as a stream: the words of a RAW file after its
/// header, or the payloads of ROS 2 `event_camera_msgs/EventPacket` messages, in any pieces.
///
/// EVT 3.0 is a 16-bit little-endian word stream (the 4 top bits name the word type). It sends
/// only what changes: a row (EVT_ADDR_Y), then single events (EVT_ADDR_X) or a base column
/// (VECT_BASE_X) and 12- or 8-pixel masks (VECT_12, VECT_8) that advance it. Time is 24 bits
/// in microseconds, in two 12-bit halves (EVT_TIME_HIGH, EVT_TIME_LOW), and wraps every
/// 2^24 us (16.8 s): the decoder unwraps it into a monotonic 64-bit time.

#include <cstdint>
#include <span>
#include <string>

#include <opencv2/core/types.hpp>

#include "evalt/core/event.hpp"

namespace evalt {

/// The parameters of the EVT decoders (`Evt3Decoder`; the RAW reader's EVT 2.0 and 2.1 ones).
struct EvtDecoderConfig {
  /// The sensor's size (width, height), pixels, each 1 .. 65535: an event outside it is an
  /// `InputError`. Required: EVT words carry no size.
  cv::Size resolution{0, 0};
  /// Microseconds, >= 0. An event up to this much older than the newest so far is clamped to
  /// the newest time, so that the stream stays non-decreasing; older is an `InputError`.
  /// Prophesee's sensors stamp events in order, so this only absorbs damage-free oddities.
  std::int64_t reorder_tolerance_us = 1000;
};

/// What an EVT decoder has seen so far.
struct EvtDecoderCounts {
  std::int64_t events = 0;    ///< events appended
  std::int64_t triggers = 0;  ///< EXT_TRIGGER words, counted and otherwise skipped
  /// Words with nothing this library reads: OTHERS, CONTINUED, reserved types, and events that
  /// come before the first time-high word (their time is unknown; Metavision drops them too).
  std::int64_t skipped_words = 0;
  std::int64_t reordered = 0;   ///< events whose time was clamped within the tolerance
  std::int64_t time_wraps = 0;  ///< times the time-high counter wrapped around
  std::int64_t t_first = -1;    ///< time of the first event, microseconds; -1 before any
  std::int64_t t_last = -1;     ///< time of the last event, microseconds; -1 before any
};

/// The checks every EVT decoder makes on what it emits: events inside the sensor, in time
/// order within the tolerance. Errors name the source and the byte offset of the word.
class EvtStreamChecks {
public:
  EvtStreamChecks(std::string source, const EvtDecoderConfig& config);

  /// The time to stamp an event of raw time `t` with: `t`, or the newest time so far when `t`
  /// is behind it within the tolerance. Throws `InputError` at `offset` beyond it.
  std::int64_t stamp(std::int64_t t, std::int64_t offset) {
    if (t >= latest_) [[likely]] {
      latest_ = t;
      return t;
    }
    return stamp_behind(t, offset);
  }
  /// Throws `InputError` at `offset` unless pixels x .. x_last of row y are inside the sensor.
  void check_pixels(std::uint32_t x_last, std::uint32_t y, std::int64_t offset) const {
    if (x_last >= width_ || y >= height_) [[unlikely]]
      throw_outside(x_last, y, offset);
  }
  /// Fills in the first and last times of `counts` from what was appended.
  void finish(EvtDecoderCounts& counts, const EventBuffer& appended_to, std::size_t before) const;
  void reset() noexcept {
    latest_ = INT64_MIN;
    reordered_ = 0;
  }
  /// Throws `InputError` at `offset`.
  [[noreturn]] void fail(std::int64_t offset, const std::string& message) const;

  std::uint32_t width() const noexcept { return width_; }
  std::uint32_t height() const noexcept { return height_; }
  std::int64_t reordered() const noexcept { return reordered_; }

private:
  std::int64_t stamp_behind(std::int64_t t, std::int64_t offset);
  [[noreturn]] void throw_outside(std::uint32_t x, std::uint32_t y, std::int64_t offset) const;

  std::string source_;
  std::uint32_t width_ = 0, height_ = 0;
  std::int64_t tolerance_us_ = 0;
  std::int64_t latest_ = INT64_MIN;
  std::int64_t reordered_ = 0;
};

/// Decodes EVT 3.0 words into events, keeping its state between calls: the bytes may come in
/// any pieces (a word split between two calls included) and decode the same.
///
/// Events before the first EVT_TIME_HIGH, before the first EVT_ADDR_Y, or vectors before the
/// first VECT_BASE_X, are skipped and counted (their time or place is unknown). A time-high that
/// falls by more than half its range is a wrap (+2^24 us); a smaller fall is time going back.
/// EVT_TIME_HIGH keeps the low half, as the format defines the time base as both halves.
class Evt3Decoder final {
public:
  using Config = EvtDecoderConfig;
  static constexpr int word_bytes = 2;
  /// The most events one word can hold (a full VECT_12).
  static constexpr int max_events_per_word = 12;

  /// `source` names the stream in errors; `first_byte_offset` is the offset of the first byte
  /// decoded in it (a RAW file's header size), so that errors point into the file. Throws
  /// `ConfigError` for a bad config.
  Evt3Decoder(std::string source, Config config, std::int64_t first_byte_offset = 0);

  /// Appends the events of `bytes` to `appended_to` (which it only grows). A trailing odd byte
  /// waits for the next call. Throws `InputError` at the byte offset of a bad word: an event
  /// outside the sensor or back in time beyond the tolerance.
  void decode(std::span<const std::uint8_t> bytes, EventBuffer& appended_to);
  /// Forgets everything: back to the state right after construction.
  void reset();

  const EvtDecoderCounts& counts() const noexcept { return counts_; }
  /// Bytes taken so far (the odd byte waiting for its pair included).
  std::int64_t bytes_decoded() const noexcept { return offset_ - first_byte_offset_ + pending_bytes_; }
  /// True when a word's first byte waits for its second (a stream that ends so is cut).
  bool has_partial_word() const noexcept { return pending_bytes_ != 0; }

private:
  void decode_word(std::uint16_t w, std::int64_t offset, EventBuffer& out);

  EvtStreamChecks checks_;
  std::int64_t first_byte_offset_;
  std::int64_t offset_;  ///< file offset of the next whole word
  EvtDecoderCounts counts_;
  std::uint8_t pending_ = 0;
  int pending_bytes_ = 0;
  // The decoder's state, as the format defines it.
  std::uint32_t y_ = 0, base_x_ = 0;
  std::uint8_t base_polarity_ = 0;
  bool have_y_ = false, have_base_ = false, have_time_ = false;
  std::uint32_t time_high_ = 0, time_low_ = 0;
  std::int64_t time_ = 0;  ///< unwrapped time of the current word, microseconds
};

}  // namespace evalt
