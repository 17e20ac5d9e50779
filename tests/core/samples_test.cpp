#include "evalt/core/samples.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <limits>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

constexpr std::int64_t int64_max = std::numeric_limits<std::int64_t>::max();

TEST(Samples, ShiftingMovesEveryLog) {
  FlightLogs logs;
  logs.imu = {{10, 0, 0, 0, 0, 0, 0}, {20, 0, 0, 0, 0, 0, 0}};
  logs.telemetry = {{15, 1, 0, 0}};
  logs.truth = {{5, 1, ""}};
  shift_times(logs, -5);
  EXPECT_EQ(logs.imu[1].t, 15);
  EXPECT_EQ(logs.telemetry[0].t, 10);
  EXPECT_EQ(logs.truth[0].t, 0);
}

TEST(Samples, AnOffsetThatOverflowsIsAnErrorAndChangesNothing) {
  FlightLogs logs;
  logs.imu = {{1'000'000, 0, 0, 0, 0, 0, 0}};
  logs.truth = {{-5, 1, ""}};
  EXPECT_THROW(shift_times(logs, int64_max), ConfigError);
  EXPECT_EQ(logs.imu[0].t, 1'000'000);  // the truth would fit, the IMU would not: nothing moved
  EXPECT_EQ(logs.truth[0].t, -5);
  EXPECT_THROW(shifted_time(std::numeric_limits<std::int64_t>::min(), -1), ConfigError);
  EXPECT_EQ(shifted_time(int64_max - 1, 1), int64_max);
}

TEST(Samples, AClockMapAddsItsDriftAwayFromItsAnchor) {
  const ClockMap clock{1'000, -20, 5'000'000};  // 20 ppm slow: 20 us per second from the anchor
  EXPECT_EQ(clock(5'000'000), 5'001'000);
  EXPECT_EQ(clock(6'000'000), 6'001'000 - 20);
  EXPECT_EQ(clock(4'000'000), 4'001'000 + 20);
  FlightLogs logs;
  logs.imu = {{5'000'000, 0, 0, 0, 0, 0, 0}, {105'000'000, 0, 0, 0, 0, 0, 0}};
  logs.telemetry = {{-95'000'000, 1, 0, 0}};
  map_times(logs, clock);
  EXPECT_EQ(logs.imu[1].t, 105'001'000 - 2'000);
  EXPECT_EQ(logs.telemetry[0].t, -95'000'000 + 1'000 + 2'000);
  // The map keeps the order of times even where the drift rounds.
  const ClockMap fast{0, 999.9, 0};
  for (std::int64_t t = -3; t < 3'000; ++t) EXPECT_LE(fast(t), fast(t + 1));
}

TEST(Samples, AClockMapOutOfRangeIsAnErrorAndChangesNothing) {
  FlightLogs logs;
  logs.imu = {{0, 0, 0, 0, 0, 0, 0}, {int64_max - 10, 0, 0, 0, 0, 0, 0}};
  EXPECT_THROW(map_times(logs, ClockMap{0, 1, 0}), ConfigError);  // the last sample would pass the end
  EXPECT_EQ(logs.imu[1].t, int64_max - 10);
  EXPECT_EQ(ClockMap({0, -1, 0})(int64_max - 10), int64_max - 10 - 9'223'372'036'855);
  EXPECT_THROW(ClockMap({0, 1001, 0})(0), ConfigError);
  EXPECT_THROW(ClockMap({0, std::numeric_limits<double>::quiet_NaN(), 0})(0), ConfigError);
  // An anchor at the other end of the range: the distance (over 2^63) is not clamped.
  const std::int64_t far = ClockMap({0, 1000, std::numeric_limits<std::int64_t>::min()})(1'000'000'000'000'000'000);
  EXPECT_LE(std::abs(far - 1'010'223'372'036'854'776), 2);
  // Far from the anchor, where a double's spacing is 1024 us, the order of times is kept.
  const ClockMap slow{0, -1000, 0};
  for (std::int64_t t = std::int64_t{1} << 62; t < (std::int64_t{1} << 62) + 5'000; ++t) {
    ASSERT_LE(slow(t), slow(t + 1)) << t;
  }
}

}  // namespace
}  // namespace evalt
