#include "evalt/core/event.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <cstring>
#include <limits>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

TEST(Event, IsSixteenBytesWithTimestampFirst) {
  EXPECT_EQ(sizeof(Event), 16u);
  EXPECT_EQ(offsetof(Event, t), 0u);
  EXPECT_EQ(offsetof(Event, x), 8u);
  EXPECT_EQ(offsetof(Event, y), 10u);
  EXPECT_EQ(offsetof(Event, polarity), 12u);
}

TEST(Event, ComparesFieldByField) {
  const Event a{.t = 5, .x = 1, .y = 2, .polarity = 1};
  Event b = a;
  EXPECT_EQ(a, b);
  b.polarity = 0;
  EXPECT_NE(a, b);
}

TEST(EventView, ViewsABufferWithoutCopying) {
  EventBuffer buffer(10);
  const EventView view(buffer);
  EXPECT_EQ(view.data(), buffer.data());
  EXPECT_EQ(view.subspan(3, 4).data(), buffer.data() + 3);
}

TEST(InputError, NamesSourceAndLine) {
  const InputError e("events.csv", InputError::Unit::line, 7, "bad x");
  EXPECT_STREQ(e.what(), "events.csv:7: bad x");
  EXPECT_EQ(e.position(), 7);
  EXPECT_EQ(e.message(), "bad x");
}

TEST(InputError, NamesByteOffset) {
  const InputError e("f.aedat4", InputError::Unit::byte, 1024, "truncated packet");
  EXPECT_STREQ(e.what(), "f.aedat4: byte 1024: truncated packet");
}

TEST(InputError, WithoutPosition) {
  const InputError e("f.csv", "empty");
  EXPECT_STREQ(e.what(), "f.csv: empty");
  EXPECT_EQ(e.unit(), InputError::Unit::none);
}

TEST(Event, TimeBehindIsExactOverAllOfInt64) {
  constexpr std::int64_t lo = std::numeric_limits<std::int64_t>::min(), hi = std::numeric_limits<std::int64_t>::max();
  EXPECT_EQ(time_behind(10, 3), 7u);
  EXPECT_EQ(time_behind(3, 10), 0u);
  EXPECT_EQ(time_behind(5, 5), 0u);
  // A hostile file's timestamps: the plain difference would overflow (undefined behaviour).
  EXPECT_EQ(time_behind(hi, lo), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(time_behind(8144142079976838656, -4898282440888117760), 13042424520864956416u);
  EXPECT_EQ(time_behind(lo, hi), 0u);
}

}  // namespace
}  // namespace evalt
