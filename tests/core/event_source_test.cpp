#include "evalt/core/event_source.hpp"

#include <gtest/gtest.h>

namespace evalt {
namespace {

TEST(EventViewSource, HandsOutTheBufferInBatches) {
  EventBuffer events(10);
  for (std::size_t i = 0; i < events.size(); ++i) events[i].t = static_cast<std::int64_t>(i);
  EventViewSource source(events, 4);
  EventBuffer batch;
  ASSERT_TRUE(source.read(batch));
  EXPECT_EQ(batch.size(), 4u);
  EXPECT_EQ(read_all(source).size(), 6u);
  EXPECT_FALSE(source.read(batch));
  EXPECT_TRUE(batch.empty());
}

}  // namespace
}  // namespace evalt
