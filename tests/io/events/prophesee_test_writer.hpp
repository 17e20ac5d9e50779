#pragma once
// Test-only encoders of events as Prophesee RAW (EVT 2.0, 2.1, 3.0) and DAT, written from the
// format descriptions, so that the readers can be tested by round trips. Not a product: they
// write what a sensor could, not everything it can.

#include <algorithm>
#include <cstdint>
#include <random>
#include <string>
#include <tuple>

#include "evalt/core/event.hpp"

namespace evalt::test::prophesee {

inline void put16(std::string& out, std::uint16_t w) {
  out.push_back(static_cast<char>(w & 0xFF));
  out.push_back(static_cast<char>(w >> 8));
}
inline void put32(std::string& out, std::uint32_t w) {
  put16(out, static_cast<std::uint16_t>(w & 0xFFFF));
  put16(out, static_cast<std::uint16_t>(w >> 16));
}
/// A 64-bit EVT 2.1 word: whole little-endian, or (`legacy_halves`, IMX636) upper half first.
inline void put64(std::string& out, std::uint64_t w, bool legacy_halves = false) {
  const auto lo = static_cast<std::uint32_t>(w), hi = static_cast<std::uint32_t>(w >> 32);
  put32(out, legacy_halves ? hi : lo);
  put32(out, legacy_halves ? lo : hi);
}

/// Random events as a sensor makes them: bursts of pixels along rows at one time, time
/// non-decreasing, sorted by (t, y, polarity, x) at each time and without duplicates (the
/// order the writers' vectors give back).
inline EventBuffer random_events(std::size_t n, int width, int height, std::int64_t t0, std::int64_t mean_gap_us,
                                 unsigned seed) {
  std::mt19937_64 rng(seed);
  EventBuffer events;
  events.reserve(n + 64);
  std::int64_t t = t0;
  while (events.size() < n) {
    t += static_cast<std::int64_t>(rng() % static_cast<std::uint64_t>(2 * mean_gap_us + 1));
    const int rows = 1 + static_cast<int>(rng() % 3);
    for (int r = 0; r < rows; ++r) {
      const auto y = static_cast<std::uint16_t>(rng() % static_cast<std::uint64_t>(height));
      const auto p = static_cast<std::uint8_t>(rng() & 1);
      const int x0 = static_cast<int>(rng() % static_cast<std::uint64_t>(width));
      const int count = 1 + static_cast<int>(rng() % 12);
      for (int k = 0; k < count; ++k) {
        const int x = x0 + static_cast<int>(rng() % 40);
        if (x < width) events.push_back({t, static_cast<std::uint16_t>(x), y, p});
      }
    }
  }
  const auto key = [](const Event& e) { return std::tuple(e.t, e.y, e.polarity, e.x); };
  std::sort(events.begin(), events.end(), [&](const Event& a, const Event& b) { return key(a) < key(b); });
  events.erase(std::unique(events.begin(), events.end()), events.end());
  return events;
}

/// "% evt 3.0" (`evt` = "3.0"), "% format EVT3;height=H;width=W" (`format` = "EVT3"), and the
/// geometry line; an empty `evt` or `format` leaves that line out, as does `geometry` false.
inline std::string raw_header(const std::string& evt, const std::string& format, int width, int height,
                              bool geometry = true, const std::string& format_options = "") {
  std::string h = "% camera_integrator_name Prophesee\n% date 2023-03-29 16:37:46\n";
  if (!evt.empty()) h += "% evt " + evt + "\n";
  if (!format.empty())
    h += "% format " + format + format_options + ";height=" + std::to_string(height) +
         ";width=" + std::to_string(width) + "\n";
  if (geometry) h += "% geometry " + std::to_string(width) + "x" + std::to_string(height) + "\n";
  return h + "% serial_number 00ca0009\n% end\n";
}

/// EVT 3.0 words for `events` (ordered as `random_events` gives them). Every `extras_every`
/// time groups (0: never) it adds an EXT_TRIGGER, an OTHERS and a CONTINUED_12 word.
inline std::string encode_evt3(EventView events, int extras_every = 0) {
  std::string out;
  bool have_high = false;
  std::int64_t high = 0;  // unwrapped: t >> 12
  int low = -1, y = -1, groups = 0;
  for (std::size_t i = 0; i < events.size();) {
    const std::int64_t t = events[i].t;
    if (!have_high || (t >> 12) != high) {
      // Steps of at most a quarter of the range, so that a reader can tell wraps.
      if (have_high)
        while ((t >> 12) - high > 1024) put16(out, static_cast<std::uint16_t>(0x8000 | ((high += 1024) & 0xFFF)));
      high = t >> 12;
      have_high = true;
      put16(out, static_cast<std::uint16_t>(0x8000 | (high & 0xFFF)));  // EVT_TIME_HIGH
      low = -1;
    }
    if ((t & 0xFFF) != low) {
      low = static_cast<int>(t & 0xFFF);
      put16(out, static_cast<std::uint16_t>(0x6000 | low));  // EVT_TIME_LOW
    }
    if (extras_every > 0 && ++groups % extras_every == 0) {
      put16(out, 0xA101);  // EXT_TRIGGER, channel 1, rising
      put16(out, 0xE00F);  // OTHERS
      put16(out, 0xF123);  // CONTINUED_12
    }
    std::size_t end = i;
    while (end < events.size() && events[end].t == t) ++end;
    for (std::size_t k = i; k < end;) {
      const Event& e = events[k];
      if (e.y != y) {
        y = e.y;
        put16(out, static_cast<std::uint16_t>(y));  // EVT_ADDR_Y
      }
      std::size_t run_end = k;  // same row and polarity
      while (run_end < end && events[run_end].y == e.y && events[run_end].polarity == e.polarity) ++run_end;
      const std::uint16_t pol = e.polarity ? 0x0800 : 0;
      while (k < run_end) {
        const int x0 = events[k].x;
        if (k + 1 == run_end || events[k + 1].x >= x0 + 12) {
          put16(out, static_cast<std::uint16_t>(0x2000 | pol | x0));  // EVT_ADDR_X
          ++k;
          continue;
        }
        put16(out, static_cast<std::uint16_t>(0x3000 | pol | x0));  // VECT_BASE_X
        int base = x0;
        while (k < run_end && events[k].x < base + 12) {
          std::size_t last = k;
          while (last < run_end && events[last].x < base + 12) ++last;
          const bool eight = events[last - 1].x < base + 8;
          std::uint16_t mask = 0;
          for (std::size_t m = k; m < last; ++m) mask = static_cast<std::uint16_t>(mask | (1u << (events[m].x - base)));
          put16(out, static_cast<std::uint16_t>((eight ? 0x5000 : 0x4000) | mask));  // VECT_8 or VECT_12
          base += eight ? 8 : 12;
          k = last;
        }
      }
    }
    i = end;
  }
  return out;
}

/// EVT 2.0 words for `events`; every `extras_every` events an EXT_TRIGGER and an OTHERS word.
inline std::string encode_evt2(EventView events, int extras_every = 0) {
  std::string out;
  std::int64_t high = -1;
  int n = 0;
  for (const Event& e : events) {
    if ((e.t >> 6) != high) {
      high = e.t >> 6;
      put32(out, 0x80000000u | static_cast<std::uint32_t>(high & 0x0FFFFFFF));  // EVT_TIME_HIGH
    }
    if (extras_every > 0 && ++n % extras_every == 0) {
      put32(out, 0xA0000000u | static_cast<std::uint32_t>((e.t & 63) << 22) | 0x100);  // EXT_TRIGGER
      put32(out, 0xE0000000u);                                                         // OTHERS
    }
    put32(out, (std::uint32_t{e.polarity} << 28) | static_cast<std::uint32_t>((e.t & 63) << 22) |
                   (std::uint32_t{e.x} << 11) | e.y);  // CD_OFF / CD_ON
  }
  return out;
}

/// EVT 2.1 words for `events`: pixels of one time, row and polarity within one 32-aligned
/// block of columns share a word.
inline std::string encode_evt21(EventView events, bool legacy_halves = false, int extras_every = 0) {
  std::string out;
  std::int64_t high = -1;
  int n = 0;
  for (std::size_t i = 0; i < events.size();) {
    const Event& e = events[i];
    if ((e.t >> 6) != high) {
      high = e.t >> 6;
      put64(out, (std::uint64_t{8} << 60) | (static_cast<std::uint64_t>(high & 0x0FFFFFFF) << 32),
            legacy_halves);  // EVT_TIME_HIGH
    }
    if (extras_every > 0 && ++n % extras_every == 0) {
      put64(out, (std::uint64_t{0xA} << 60) | (std::uint64_t{1} << 32), legacy_halves);  // EXT_TRIGGER
      put64(out, std::uint64_t{0xE} << 60, legacy_halves);                               // OTHERS
    }
    const std::uint32_t block = e.x & ~31u;
    std::uint32_t mask = 0;
    std::size_t k = i;
    for (; k < events.size() && events[k].t == e.t && events[k].y == e.y && events[k].polarity == e.polarity &&
           (events[k].x & ~31u) == block;
         ++k)
      mask |= 1u << (events[k].x - block);
    put64(out,
          (std::uint64_t{e.polarity} << 60) | (static_cast<std::uint64_t>(e.t & 63) << 54) |
              (std::uint64_t{block} << 43) | (std::uint64_t{e.y} << 32) | mask,
          legacy_halves);  // EVT_NEG / EVT_POS
    i = k;
  }
  return out;
}

inline std::string dat_header(int width, int height) {
  return "% Data file containing CD events\n% Date 2020-09-14 14:18:29\n% Version 2\n% Width " + std::to_string(width) +
         "\n% Height " + std::to_string(height) + "\n";
}

/// A DAT file: header, type EventCD (12) of size 8, records (time modulo 2^32).
inline std::string encode_dat(EventView events, int width, int height) {
  std::string out = dat_header(width, height);
  out.push_back(12);
  out.push_back(8);
  for (const Event& e : events) {
    put32(out, static_cast<std::uint32_t>(e.t & 0xFFFFFFFF));
    put32(out, std::uint32_t{e.x} | (std::uint32_t{e.y} << 14) | (std::uint32_t{e.polarity} << 28));
  }
  return out;
}

}  // namespace evalt::test::prophesee
