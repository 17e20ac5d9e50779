#include "evalt/pipeline/throughput.hpp"

#include <gtest/gtest.h>

#include "evalt/core/error.hpp"
#include "evalt/io/aedat4.hpp"
#include "evalt/io/sample_csv.hpp"

namespace evalt {
namespace {

ReplayFlight tiny() {
  const std::filesystem::path dir = std::filesystem::path(EVALT_DATA_DIR) / "flight-tiny";
  ReplayFlight f;
  f.camera = read_camera_yaml(dir / "camera.yaml");
  Aedat4Reader r(dir / "events.aedat4");
  EventBuffer b;
  while (r.read_events(b)) f.events.insert(f.events.end(), b.begin(), b.end());
  f.imu = read_imu_csv(dir / "imu.csv");
  f.telemetry = read_telemetry_csv(dir / "telemetry.csv");
  return f;
}

TEST(Throughput, MeasuresEverySliceAtTheRequestedRate) {
  const ReplayFlight f = tiny();
  const ThroughputCase c = measure_throughput(f, {}, 2.0, 20'000, 1, 10);
  EXPECT_EQ(c.slices, 10);
  EXPECT_GT(c.mean_ms, 0);
  EXPECT_GE(c.max_ms, c.mean_ms);
  EXPECT_NEAR(c.slack_ms, 20 - c.mean_ms, 1e-9);
  EXPECT_GT(c.accumulate_ms, 0);
  // Densifying 30x makes accumulation costlier and leaves the per-slice stages alike.
  const ThroughputCase dense = measure_throughput(f, {}, 60.0, 20'000, 1, 10);
  EXPECT_GT(dense.accumulate_ms, 5 * c.accumulate_ms);
}

TEST(Throughput, RejectsDegenerateInput) {
  ReplayFlight empty;
  EXPECT_THROW(measure_throughput(empty, {}, 1, 10'000, 1), ConfigError);
  const ReplayFlight f = tiny();
  EXPECT_THROW(measure_throughput(f, {}, 1, 10'000, 0), ConfigError);
  // 60 windows of 20 ms fit in the 2 s flight.
  EXPECT_NO_THROW(measure_throughput(f, {}, 1, 20'000, 1, 60));
}

}  // namespace
}  // namespace evalt
