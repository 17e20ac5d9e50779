#include "evalt/slicing/slicer.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

/// A slice as the tests compare it: owning copy of the events.
struct Cut {
  std::int64_t t_begin, t_end, index;
  EventBuffer events;
  friend bool operator==(const Cut&, const Cut&) = default;
};

std::ostream& operator<<(std::ostream& os, const Cut& c) {
  return os << "[" << c.t_begin << ", " << c.t_end << ") #" << c.index << " n=" << c.events.size();
}

/// Pushes `events` in batches of `batch` and returns every slice, flushed at the end.
std::vector<Cut> slice_all(Slicer::Config config, const EventBuffer& events, std::size_t batch) {
  Slicer slicer(config);
  std::vector<Cut> cuts;
  auto sink = [&](const Slice& s) {
    cuts.push_back({s.t_begin, s.t_end, s.index, EventBuffer(s.events.begin(), s.events.end())});
  };
  for (std::size_t i = 0; i < events.size(); i += batch) {
    slicer.push(EventView(events).subspan(i, std::min(batch, events.size() - i)), sink);
  }
  slicer.flush(sink);
  return cuts;
}

/// The same through push_parts: parts glued back together per slice. Every part must be a
/// non-empty view into the batch it came from.
std::vector<Cut> slice_all_in_parts(Slicer::Config config, const EventBuffer& events, std::size_t batch) {
  Slicer slicer(config);
  std::vector<Cut> cuts;
  EventBuffer current;
  bool views_ok = true;
  auto on_end = [&](const SliceEnd& e) {
    if (e.events != current.size()) views_ok = false;
    cuts.push_back({e.t_begin, e.t_end, e.index, current});
    current.clear();
  };
  for (std::size_t i = 0; i < events.size(); i += batch) {
    const EventView b = EventView(events).subspan(i, std::min(batch, events.size() - i));
    slicer.push_parts(
        b,
        [&](EventView part) {
          if (part.empty() || part.data() < b.data() || part.data() + part.size() > b.data() + b.size())
            views_ok = false;
          current.insert(current.end(), part.begin(), part.end());
        },
        on_end);
  }
  slicer.flush_parts(on_end);
  EXPECT_TRUE(views_ok) << "a part was empty, not a view into its batch, or the count was wrong";
  return cuts;
}

EventBuffer at_times(std::initializer_list<std::int64_t> times) {
  EventBuffer events;
  std::uint16_t x = 0;
  for (const auto t : times) events.push_back({.t = t, .x = x++, .y = 0, .polarity = 1});
  return events;
}

std::vector<std::int64_t> times_of(const Cut& c) {
  std::vector<std::int64_t> t;
  for (const auto& e : c.events) t.push_back(e.t);
  return t;
}

EventBuffer random_stream(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  EventBuffer events(n);
  std::int64_t t = 5'000;
  for (auto& e : events) {
    // Bursts and silences, so that some windows are empty.
    t += (rng() % 100 == 0) ? 30'000 + rng() % 50'000 : rng() % 40;
    e = {.t = t,
         .x = static_cast<std::uint16_t>(rng() % 640),
         .y = static_cast<std::uint16_t>(rng() % 480),
         .polarity = static_cast<std::uint8_t>(rng() % 2)};
  }
  return events;
}

TEST(Slicer, TimeWindowsAreHalfOpenFromTheFirstEvent) {
  Slicer::Config c;
  c.window_us = 10;
  const auto cuts = slice_all(c, at_times({100, 105, 109, 110, 119, 120}), 100);
  ASSERT_EQ(cuts.size(), 3u);
  EXPECT_EQ(cuts[0].t_begin, 100);
  EXPECT_EQ(cuts[0].t_end, 110);
  EXPECT_EQ(times_of(cuts[0]), (std::vector<std::int64_t>{100, 105, 109}));
  EXPECT_EQ(times_of(cuts[1]), (std::vector<std::int64_t>{110, 119}));
  // The last window is flushed with its nominal end.
  EXPECT_EQ(cuts[2].t_begin, 120);
  EXPECT_EQ(cuts[2].t_end, 130);
  EXPECT_EQ(times_of(cuts[2]), (std::vector<std::int64_t>{120}));
  EXPECT_EQ(cuts[1].index, 1);
}

TEST(Slicer, EmptyWindowsAreEmittedWithTheirTimes) {
  Slicer::Config c;
  c.window_us = 10;
  const auto cuts = slice_all(c, at_times({0, 35}), 100);
  ASSERT_EQ(cuts.size(), 4u);
  EXPECT_EQ(cuts[1].t_begin, 10);
  EXPECT_EQ(cuts[1].t_end, 20);
  EXPECT_TRUE(cuts[1].events.empty());
  EXPECT_TRUE(cuts[2].events.empty());
  EXPECT_EQ(cuts[3].t_begin, 30);
  EXPECT_EQ(times_of(cuts[3]), (std::vector<std::int64_t>{35}));
}

TEST(Slicer, ClockJumpBecomesOneEmptySlice) {
  Slicer::Config c;
  c.window_us = 10;
  c.max_empty_slices = 5;
  const auto cuts = slice_all(c, at_times({0, 1'000'003, 1'000'004}), 100);
  ASSERT_EQ(cuts.size(), 3u);
  EXPECT_EQ(cuts[1].t_begin, 10);
  EXPECT_EQ(cuts[1].t_end, 1'000'003);
  EXPECT_TRUE(cuts[1].events.empty());
  EXPECT_EQ(cuts[2].t_begin, 1'000'003);
  EXPECT_EQ(cuts[2].events.size(), 2u);
}

TEST(Slicer, StartTimeAlignsWindowsAndDropsEarlierEvents) {
  Slicer::Config c;
  c.window_us = 10;
  c.start_time_us = 50;
  Slicer slicer(c);
  std::vector<Cut> cuts;
  auto sink = [&](const Slice& s) { cuts.push_back({s.t_begin, s.t_end, s.index, {}}); };
  const auto events = at_times({40, 49, 50, 61});
  slicer.push(EventView(events).subspan(0, 1), sink);
  slicer.push(EventView(events).subspan(1), sink);
  ASSERT_EQ(cuts.size(), 1u);  // [60, 70) is still open
  EXPECT_EQ(cuts[0].t_begin, 50);
  EXPECT_EQ(cuts[0].t_end, 60);
  slicer.flush(sink);
  ASSERT_EQ(cuts.size(), 2u);
  EXPECT_EQ(cuts[1].t_begin, 60);
  EXPECT_EQ(slicer.events_dropped(), 2);
}

TEST(Slicer, WindowSetInsideTheCallbackAppliesToTheNextSlice) {
  Slicer::Config c;
  c.window_us = 10;
  Slicer slicer(c);
  std::vector<std::pair<std::int64_t, std::int64_t>> spans;
  const auto events = at_times({0, 5, 12, 14, 17, 26, 40});
  slicer.push(events, [&](const Slice& s) {
    spans.emplace_back(s.t_begin, s.t_end);
    if (s.index == 0) slicer.set_window_us(4);
  });
  // [0,10) then 4 us windows: [10,14) [14,18) [18,22) [22,26) [26,30) ... up to the one holding 40
  ASSERT_GE(spans.size(), 3u);
  EXPECT_EQ(spans[0], std::make_pair(std::int64_t{0}, std::int64_t{10}));
  EXPECT_EQ(spans[1], std::make_pair(std::int64_t{10}, std::int64_t{14}));
  EXPECT_EQ(spans[2], std::make_pair(std::int64_t{14}, std::int64_t{18}));
  EXPECT_EQ(spans.back().second, 38);
}

/// One config per mode: 10 ms windows, `count` events, `trigger` events in a 20x20 block.
std::vector<Slicer::Config> every_mode(std::size_t count, std::int32_t trigger) {
  Slicer::Config time;
  time.window_us = 10'000;
  Slicer::Config by_count;
  by_count.mode = Slicer::Mode::event_count;
  by_count.event_count = count;
  Slicer::Config area;
  area.mode = Slicer::Mode::area_count;
  area.block_trigger = trigger;
  return {time, by_count, area};
}

TEST(Slicer, BoundariesDoNotDependOnBatching) {
  const EventBuffer events = random_stream(200'000, 11);
  for (const auto& config : every_mode(3333, 25)) {
    const auto reference = slice_all(config, events, 100'000);
    ASSERT_GT(reference.size(), 20u);
    EXPECT_EQ(slice_all(config, events, 1), reference);
    EXPECT_EQ(slice_all(config, events, 7), reference);
    EXPECT_EQ(slice_all(config, events, events.size()), reference);
  }
}

TEST(Slicer, PartsReassembleToTheSameSlices) {
  const EventBuffer events = random_stream(120'000, 13);
  for (const auto& config : every_mode(2500, 12)) {
    const auto reference = slice_all(config, events, events.size());
    ASSERT_GT(reference.size(), 20u);
    EXPECT_EQ(slice_all_in_parts(config, events, 1), reference);
    EXPECT_EQ(slice_all_in_parts(config, events, 999), reference);
    EXPECT_EQ(slice_all_in_parts(config, events, events.size()), reference);
  }
}

TEST(Slicer, TimeSlicesPartitionTheStream) {
  // Property: every event lands in exactly one slice, inside its interval, and the windows tile time.
  const EventBuffer events = random_stream(50'000, 5);
  Slicer::Config c;
  c.window_us = 7'000;
  const auto cuts = slice_all(c, events, 4096);
  std::size_t total = 0;
  for (std::size_t i = 0; i < cuts.size(); ++i) {
    if (i > 0) {
      EXPECT_EQ(cuts[i].t_begin, cuts[i - 1].t_end);
    }
    EXPECT_EQ(cuts[i].index, static_cast<std::int64_t>(i));
    for (const auto& e : cuts[i].events) {
      EXPECT_GE(e.t, cuts[i].t_begin);
      EXPECT_LT(e.t, cuts[i].t_end);
    }
    total += cuts[i].events.size();
  }
  EXPECT_EQ(total, events.size());
}

TEST(Slicer, SliceInsideOneBatchIsAViewIntoIt) {
  Slicer::Config c;
  c.window_us = 10;
  Slicer slicer(c);
  const auto events = at_times({0, 1, 2, 15});
  const Event* first = nullptr;
  slicer.push(events, [&](const Slice& s) { first = s.events.data(); });
  EXPECT_EQ(first, events.data());
}

TEST(Slicer, EventCountSlices) {
  Slicer::Config c;
  c.mode = Slicer::Mode::event_count;
  c.event_count = 2;
  const auto cuts = slice_all(c, at_times({3, 4, 4, 9, 20}), 100);
  ASSERT_EQ(cuts.size(), 3u);
  EXPECT_EQ(times_of(cuts[0]), (std::vector<std::int64_t>{3, 4}));
  EXPECT_EQ(cuts[0].t_begin, 3);
  EXPECT_EQ(cuts[0].t_end, 5);
  EXPECT_EQ(times_of(cuts[1]), (std::vector<std::int64_t>{4, 9}));
  EXPECT_EQ(times_of(cuts[2]), (std::vector<std::int64_t>{20}));  // flushed remainder
}

TEST(Slicer, AreaCountCutsWhenOneBlockReachesTheTrigger) {
  Slicer::Config c;
  c.mode = Slicer::Mode::area_count;
  c.resolution = {40, 20};
  c.block = {20, 20};  // two blocks: x < 20 and x >= 20
  c.block_trigger = 3;
  EventBuffer events;
  auto add = [&](std::int64_t t, std::uint16_t x) { events.push_back({.t = t, .x = x, .y = 5, .polarity = 1}); };
  add(1, 0);
  add(2, 25);
  add(3, 19);
  add(4, 39);
  add(5, 30);  // third in block 1: cut here
  add(6, 1);   // block 0 had 2, but counters restart
  add(7, 2);
  add(8, 3);  // third in block 0 since the cut
  add(9, 4);
  const auto cuts = slice_all(c, events, 100);
  ASSERT_EQ(cuts.size(), 3u);
  EXPECT_EQ(times_of(cuts[0]), (std::vector<std::int64_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(cuts[0].t_end, 6);
  EXPECT_EQ(times_of(cuts[1]), (std::vector<std::int64_t>{6, 7, 8}));
  EXPECT_EQ(times_of(cuts[2]), (std::vector<std::int64_t>{9}));
}

TEST(Slicer, AreaCountBoundsAreChecked) {
  Slicer::Config c;
  c.mode = Slicer::Mode::area_count;
  c.resolution = {40, 20};
  c.block = {20, 20};
  Slicer slicer(c);
  auto ignore = [](const Slice&) {};
  const Event edge{.t = 0, .x = 39, .y = 19};
  EXPECT_NO_THROW(slicer.push(std::span(&edge, 1), ignore));
  const Event outside{.t = 1, .x = 40, .y = 0};
  EXPECT_THROW(slicer.push(std::span(&outside, 1), ignore), InputError);
}

TEST(Slicer, EventsGoingBackAcrossBatchesThrow) {
  Slicer slicer;
  auto ignore = [](const Slice&) {};
  const auto a = at_times({100, 200});
  const auto b = at_times({150});
  slicer.push(a, ignore);
  EXPECT_THROW(slicer.push(b, ignore), InputError);
}

TEST(Slicer, RejectsBadConfig) {
  Slicer::Config c;
  c.window_us = 0;
  EXPECT_THROW(Slicer{c}, ConfigError);
  c = {};
  c.mode = Slicer::Mode::event_count;
  c.event_count = 0;
  EXPECT_THROW(Slicer{c}, ConfigError);
  c = {};
  c.mode = Slicer::Mode::area_count;
  c.block = {0, 20};
  EXPECT_THROW(Slicer{c}, ConfigError);
  Slicer ok;
  EXPECT_THROW(ok.set_window_us(-5), ConfigError);
}

TEST(Slicer, NoAllocationAfterWarmUp) {
  // A slice spanning batches is gathered in the pending buffer, which keeps its capacity: once
  // it has held the largest such slice its storage address stays put.
  const EventBuffer events = random_stream(100'000, 9);
  Slicer::Config c;
  c.window_us = 10'000;
  Slicer slicer(c);
  std::vector<const Event*> gathered;
  auto sink = [&](const Slice& s) {
    const bool view_into_batch =
        s.events.empty() || (s.events.data() >= events.data() && s.events.data() < events.data() + events.size());
    if (!view_into_batch) gathered.push_back(s.events.data());
  };
  for (std::size_t i = 0; i < events.size(); i += 1000) slicer.push(EventView(events).subspan(i, 1000), sink);
  ASSERT_GT(gathered.size(), 50u);
  std::size_t moved = 0;
  for (std::size_t i = 1; i < gathered.size(); ++i) moved += gathered[i] != gathered[i - 1];
  EXPECT_LE(moved, 12u);  // geometric growth: a handful of reallocations, then none
}

}  // namespace
}  // namespace evalt
