// Evt3Decoder: hand-built EVT 3.0 word streams with every word type, wraps, splits of the
// bytes at every boundary, and the errors.
#include "evalt/io/events/evt3_decoder.hpp"

#include <gtest/gtest.h>

#include <initializer_list>
#include <string>
#include <vector>

#include "evalt/core/error.hpp"
#include "io/events/prophesee_test_writer.hpp"

namespace evalt {
namespace {

using test::prophesee::put16;

std::vector<std::uint8_t> words(std::initializer_list<std::uint16_t> ws) {
  std::string s;
  for (const std::uint16_t w : ws) put16(s, w);
  return {s.begin(), s.end()};
}

const EvtDecoderConfig vga{{640, 480}, 1000};

// Every word type once, a VECT_12 and a VECT_8 continuing from one base, and a time-high wrap.
const std::vector<std::uint8_t> frame = words({
    0x8123,  // EVT_TIME_HIGH 0x123: time 0x123000
    0x6456,  // EVT_TIME_LOW 0x456: time 0x123456 = 1193046 us
    0x0064,  // EVT_ADDR_Y y = 100, master camera
    0x2832,  // EVT_ADDR_X polarity 1, x = 50: event (50, 100) ON
    0x3100,  // VECT_BASE_X polarity 0, x = 256
    0x4805,  // VECT_12 mask 0x805: bits 0, 2, 11: x = 256, 258, 267 OFF; base 268
    0x5081,  // VECT_8 mask 0x81: bits 0, 7: x = 268, 275 OFF; base 276
    0x7003,  // CONTINUED_4: skipped
    0xA101,  // EXT_TRIGGER channel 1, value 1: counted
    0xE001,  // OTHERS: skipped
    0xF0AB,  // CONTINUED_12: skipped
    0x6457,  // EVT_TIME_LOW 0x457: time 0x123457 = 1193047 us
    0x0865,  // EVT_ADDR_Y y = 101, slave camera bit set
    0x2000,  // EVT_ADDR_X polarity 0, x = 0: event (0, 101) OFF
    0x8FFF,  // EVT_TIME_HIGH 0xFFF (a rise: no wrap): time 0xFFF457
    0x6000,  // EVT_TIME_LOW 0: time 0xFFF000 = 16773120 us
    0x2001,  // EVT_ADDR_X polarity 0, x = 1: event (1, 101) OFF
    0x8000,  // EVT_TIME_HIGH 0 (a fall by 0xFFF: the wrap): time 2^24 = 16777216 us
    0x6010,  // EVT_TIME_LOW 0x10: time 16777232 us
    0x2802,  // EVT_ADDR_X polarity 1, x = 2: event (2, 101) ON
});

const EventBuffer frame_events = {
    {1193046, 50, 100, 1},  {1193046, 256, 100, 0}, {1193046, 258, 100, 0},
    {1193046, 267, 100, 0}, {1193046, 268, 100, 0}, {1193046, 275, 100, 0},
    {1193047, 0, 101, 0},   {16773120, 1, 101, 0},  {16777232, 2, 101, 1},
};

TEST(Evt3Decoder, DecodesEveryWordTypeExactly) {
  Evt3Decoder decoder("cam", vga);
  EventBuffer out;
  decoder.decode(frame, out);
  EXPECT_EQ(out, frame_events);
  const EvtDecoderCounts& c = decoder.counts();
  EXPECT_EQ(c.events, 9);
  EXPECT_EQ(c.triggers, 1);
  EXPECT_EQ(c.skipped_words, 3);
  EXPECT_EQ(c.time_wraps, 1);
  EXPECT_EQ(c.reordered, 0);
  EXPECT_EQ(c.t_first, 1193046);
  EXPECT_EQ(c.t_last, 16777232);
  EXPECT_FALSE(decoder.has_partial_word());
  EXPECT_EQ(decoder.bytes_decoded(), static_cast<std::int64_t>(frame.size()));
}

TEST(Evt3Decoder, SplitAtEveryByteDecodesTheSame) {
  for (std::size_t cut = 0; cut <= frame.size(); ++cut) {
    Evt3Decoder decoder("cam", vga);
    EventBuffer out;
    decoder.decode(std::span(frame).first(cut), out);
    EXPECT_EQ(decoder.has_partial_word(), cut % 2 == 1);
    decoder.decode(std::span(frame).subspan(cut), out);
    EXPECT_EQ(out, frame_events) << "cut at " << cut;
  }
  Evt3Decoder bytewise("cam", vga);
  EventBuffer out;
  for (const std::uint8_t& b : frame) bytewise.decode(std::span(&b, 1), out);
  EXPECT_EQ(out, frame_events);
  EXPECT_EQ(bytewise.counts().triggers, 1);
}

TEST(Evt3Decoder, ResetStartsOver) {
  Evt3Decoder decoder("cam", vga);
  EventBuffer out;
  decoder.decode(frame, out);
  decoder.decode(std::span(frame).first(1), out);
  decoder.reset();
  EXPECT_EQ(decoder.counts().events, 0);
  EXPECT_FALSE(decoder.has_partial_word());
  out.clear();
  decoder.decode(frame, out);
  EXPECT_EQ(out, frame_events);  // the wrap counted once again, not twice
}

TEST(Evt3Decoder, EventsWithoutTimeRowOrBaseAreSkippedAndCounted) {
  Evt3Decoder decoder("cam", vga);
  EventBuffer out;
  decoder.decode(words({
                     0x0005,  // EVT_ADDR_Y 5
                     0x2001,  // EVT_ADDR_X before any time: skipped
                     0x8001,  // EVT_TIME_HIGH 1: time 4096
                     0x4001,  // VECT_12 before any VECT_BASE_X: skipped
                     0x3010,  // VECT_BASE_X x = 16
                     0x4000,  // VECT_12 with no pixel: base 28
                     0x5003,  // VECT_8 bits 0, 1: x = 28, 29 OFF at 4096 us
                     0x1234,  // a reserved type: skipped
                 }),
                 out);
  EXPECT_EQ(out, (EventBuffer{{4096, 28, 5, 0}, {4096, 29, 5, 0}}));
  EXPECT_EQ(decoder.counts().skipped_words, 3);
  Evt3Decoder no_row("cam", vga);
  out.clear();
  no_row.decode(words({0x8001, 0x2001}), out);  // time, but no EVT_ADDR_Y yet
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(no_row.counts().skipped_words, 1);
}

TEST(Evt3Decoder, UnwrapsManyWrapsIntoMonotonicTime) {
  Evt3Decoder decoder("cam", vga);
  EventBuffer out;
  // Time-high 0, 0x801, 0 (a fall by 2049, over half the range: a wrap), 0x801, 0 (a wrap).
  decoder.decode(words({0x0000, 0x8000, 0x2000, 0x8801, 0x2001, 0x8000, 0x2002, 0x8801, 0x8000, 0x6001, 0x2003}), out);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0].t, 0);
  EXPECT_EQ(out[1].t, 0x801000);
  EXPECT_EQ(out[2].t, 1 << 24);
  EXPECT_EQ(out[3].t, (2 << 24) + 1);
  EXPECT_EQ(decoder.counts().time_wraps, 2);
}

void expect_error_at(const std::vector<std::uint8_t>& bytes, std::int64_t offset, const std::string& part) {
  Evt3Decoder decoder("cam.raw", vga, 100);
  EventBuffer out;
  try {
    decoder.decode(bytes, out);
    FAIL() << "no error, expected one at byte " << offset;
  } catch (const InputError& e) {
    EXPECT_EQ(e.position(), offset) << e.what();
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    EXPECT_EQ(e.source(), "cam.raw");
  }
}

TEST(Evt3Decoder, EventOutsideTheSensorIsAnErrorAtItsWord) {
  // EVT_ADDR_Y 480 (one past the last row), then EVT_ADDR_X: the fourth word, at 100 + 6.
  expect_error_at(words({0x8000, 0x6000, 0x01E0, 0x2000}), 106, "(0, 480) outside the 640x480 sensor");
  // EVT_ADDR_X x = 640.
  expect_error_at(words({0x8000, 0x0000, 0x2280}), 104, "(640, 0) outside");
  // VECT_BASE_X 636, VECT_12 bit 4: x = 640.
  expect_error_at(words({0x8000, 0x0000, 0x327C, 0x4010}), 106, "(640, 0) outside");
  // ... while bit 3 (x = 639) is inside.
  Evt3Decoder decoder("cam", vga);
  EventBuffer out;
  decoder.decode(words({0x8000, 0x0000, 0x327C, 0x4008}), out);
  EXPECT_EQ(out, (EventBuffer{{0, 639, 0, 0}}));
}

TEST(Evt3Decoder, TimeGoingBackIsClampedWithinTheToleranceAndAnErrorBeyond) {
  // Time 0x10800 (67584 us), an event, then EVT_TIME_LOW 0x600: back 512 us, clamped.
  Evt3Decoder decoder("cam", vga);
  EventBuffer out;
  decoder.decode(words({0x8010, 0x6800, 0x0000, 0x2000, 0x6600, 0x2001, 0x6900, 0x2002}), out);
  EXPECT_EQ(out, (EventBuffer{{67584, 0, 0, 0}, {67584, 1, 0, 0}, {67840, 2, 0, 0}}));
  EXPECT_EQ(decoder.counts().reordered, 1);
  // Back 2048 us: an error at the event that would carry it (the sixth word).
  expect_error_at(words({0x8010, 0x6800, 0x0000, 0x2000, 0x6000, 0x2001}), 110, "goes back 2048 us");
  // A time-high falling by less than half its range is time going back, not a wrap.
  expect_error_at(words({0x8900, 0x0000, 0x2000, 0x8100, 0x2001}), 108, "goes back");
}

TEST(Evt3Decoder, RefusesABadConfig) {
  EXPECT_THROW(Evt3Decoder("cam", {{0, 480}, 1000}), ConfigError);
  EXPECT_THROW(Evt3Decoder("cam", {{640, 480}, -1}), ConfigError);
}

}  // namespace
}  // namespace evalt
