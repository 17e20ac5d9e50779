#include "evalt/pipeline/sensor_sync.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

std::vector<ImuSample> gyro(std::int64_t from, std::int64_t to, std::int64_t step, double wz) {
  std::vector<ImuSample> out;
  for (std::int64_t t = from; t <= to; t += step) out.push_back({t, 0, 0, wz, 0, 0, -9.81});
  return out;
}

TelemetrySample state(std::int64_t t, double airspeed, double roll, double pitch,
                      std::optional<double> groundspeed = {}) {
  return {t, airspeed, roll, pitch, std::nullopt, groundspeed};
}

TEST(SensorSync, ReadyUntilTheLaterOfTheTwoEnds) {
  SensorSync sync({}, {});
  EXPECT_EQ(sync.ready_until(), std::numeric_limits<std::int64_t>::min());
  sync.push_imu(gyro(0, 100'000, 1'000, 0));
  EXPECT_EQ(sync.ready_until(), std::numeric_limits<std::int64_t>::min());  // no telemetry yet
  const std::vector<TelemetrySample> t = {state(0, 15, 0, 0), state(60'000, 15, 0, 0)};
  sync.push_telemetry(t);
  EXPECT_EQ(sync.ready_until(), 60'000);
  // Events wait for the sensors at most max_lag_us behind the newest event.
  EXPECT_EQ(sync.events_ready_until(100'000), 60'000);
  EXPECT_EQ(sync.events_ready_until(900'000), 400'000);
}

TEST(SensorSync, RotationIsReadyWaitOrGap) {
  // The IMU rotated by 90 degrees about z into the camera: a rate about z stays about z.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  SensorSync sync({}, {R, Eigen::Vector3d(0, 0, 0.25)});
  sync.push_imu(gyro(10'000, 50'000, 1'250, 1.25));
  const auto r = sync.rotation(20'000, 40'000);
  ASSERT_TRUE(r.ready());
  EXPECT_NEAR(r.value.mean_rate.z(), 1.0, 1e-12);  // bias removed
  EXPECT_NEAR(r.value.interval_s, 0.02, 1e-12);
  EXPECT_EQ(sync.rotation(40'000, 60'000).status, SensorStatus::wait);  // the IMU may still come
  EXPECT_EQ(sync.rotation(0, 20'000).status, SensorStatus::gap);        // before the first sample
}

TEST(SensorSync, FlightStateIsInterpolatedButNeverAcrossALongGap) {
  SensorSync::Config c;
  c.max_telemetry_gap_us = 100'000;
  SensorSync sync(c, {});
  const std::vector<TelemetrySample> t = {state(0, 10, 0.1, -0.2, 12), state(100'000, 20, 0.3, 0.2, 14),
                                          state(200'001, 30, 0.5, 0.0)};
  sync.push_telemetry(t);
  const auto mid = sync.flight_state(25'000);
  ASSERT_TRUE(mid.ready());
  EXPECT_EQ(mid.value.t, 25'000);
  EXPECT_DOUBLE_EQ(mid.value.airspeed, 12.5);
  EXPECT_DOUBLE_EQ(mid.value.roll, 0.15);
  EXPECT_DOUBLE_EQ(mid.value.pitch, -0.1);
  EXPECT_DOUBLE_EQ(*mid.value.groundspeed, 12.5);
  EXPECT_FALSE(mid.value.yaw.has_value());
  // 25'000 lay in a gap of exactly the longest bridged; 150'000 lies in one a microsecond longer.
  EXPECT_TRUE(sync.flight_state(100'000).ready());
  EXPECT_EQ(sync.flight_state(150'000).status, SensorStatus::gap);
  EXPECT_FALSE(sync.flight_state(150'000).value.groundspeed.has_value());
  EXPECT_EQ(sync.flight_state(-1).status, SensorStatus::gap);
  EXPECT_EQ(sync.flight_state(200'002).status, SensorStatus::wait);
  EXPECT_EQ(sync.flight_state(200'001).value.airspeed, 30);
}

TEST(SensorSync, YawAndTheGroundVelocityAreInterpolatedTheShortWayRound) {
  SensorSync sync({}, {});
  TelemetrySample a{0, 15, 0, 0, 179 * std::numbers::pi / 180, 15},
      b{20'000, 15, 0, 0, -179 * std::numbers::pi / 180, 15};
  a.vn = -15;
  a.ve = 0.5;
  a.vd = 1;
  b.vn = -15;
  b.ve = -0.5;
  b.vd = 2;
  sync.push_telemetry(std::vector<TelemetrySample>{a, b});
  const auto mid = sync.flight_state(10'000);
  ASSERT_TRUE(mid.ready());
  ASSERT_TRUE(mid.value.has_ground_velocity());
  EXPECT_NEAR(std::abs(*mid.value.yaw), std::numbers::pi, 1e-12);  // through 180, not through 0
  EXPECT_NEAR(*mid.value.ve, 0, 1e-12);
  EXPECT_NEAR(*mid.value.vd, 1.5, 1e-12);
  const auto quarter = sync.flight_state(5'000);
  EXPECT_NEAR(*quarter.value.yaw, 179.5 * std::numbers::pi / 180, 1e-12);
}

TEST(SensorSync, RollIsInterpolatedTheShortWayRoundThroughInverted) {
  SensorSync sync({}, {});
  const double deg = std::numbers::pi / 180;
  sync.push_telemetry(
      std::vector<TelemetrySample>{{0, 15, 178 * deg, 0.1, 0, 15}, {20'000, 15, -178 * deg, 0.2, 0, 15}});
  const auto mid = sync.flight_state(10'000);
  ASSERT_TRUE(mid.ready());
  EXPECT_NEAR(std::abs(mid.value.roll), std::numbers::pi, 1e-12);  // inverted, not wings level
  EXPECT_NEAR(mid.value.pitch, 0.15, 1e-12);
  EXPECT_NEAR(sync.flight_state(5'000).value.roll, 179 * deg, 1e-12);
  EXPECT_NEAR(sync.flight_state(15'000).value.roll, -179 * deg, 1e-12);
}

TEST(SensorSync, TimeMustNotGoBackAcrossPushes) {
  SensorSync sync({}, {});
  sync.push_imu(gyro(0, 10'000, 1'000, 0));
  EXPECT_THROW(sync.push_imu(gyro(5'000, 6'000, 1'000, 0)), InputError);
  const std::vector<TelemetrySample> a = {state(100, 15, 0, 0)}, b = {state(99, 15, 0, 0)};
  sync.push_telemetry(a);
  EXPECT_THROW(sync.push_telemetry(b), InputError);
}

TEST(SensorSync, ForgetsWhatNoLookupCanNeedOnAnEndlessStream) {
  SensorSync::Config c;
  c.keep_history_us = 100'000;
  c.forget_above_samples = 1000;
  SensorSync sync(c, {});
  std::size_t most = 0;
  for (std::int64_t second = 0; second < 20; ++second) {
    sync.push_imu(gyro(second * 1'000'000, second * 1'000'000 + 999'000, 1'000, 0));
    sync.forget_before(second * 1'000'000 + 500'000);
    most = std::max(most, sync.imu_samples());
  }
  EXPECT_LE(most, 3000u);  // bounded by a few seconds' worth, not the 20000 pushed
  EXPECT_TRUE(sync.rotation(19'450'000, 19'460'000).ready());
  const auto before = sync.rotation(1'000'000, 1'010'000);
  EXPECT_EQ(before.status, SensorStatus::gap);  // forgotten long ago
}

TEST(SensorSync, RejectsABadConfig) {
  SensorSync::Config c;
  c.max_lag_us = -1;
  EXPECT_THROW(SensorSync(c, {}), ConfigError);
  c = {};
  c.max_telemetry_gap_us = 0;
  EXPECT_THROW(SensorSync(c, {}), ConfigError);
}

}  // namespace
}  // namespace evalt
