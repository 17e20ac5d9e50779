#include "evalt/core/samples.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace evalt
