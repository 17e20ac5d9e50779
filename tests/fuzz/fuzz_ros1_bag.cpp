// Fuzz target: ROS 1 bags, strict and salvaging, through the container (every message of every
// topic) and through BagReader (events, IMU, poses, ranges). Anything but data, an
// `InputError` or a `ConfigError` (two candidate topics of one stream) is a finding, and so is
// data that breaks the readers' promises.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <numeric>
#include <vector>

#include "evalt/core/error.hpp"
#include "evalt/io/bags/bag_reader.hpp"
#include "evalt/io/bags/ros1_bag.hpp"
#include "fuzz_input.hpp"

namespace {

template <class Sample>
void check_order(const std::vector<Sample>& samples) {
  for (std::size_t i = 1; i < samples.size(); ++i)
    if (samples[i].t < samples[i - 1].t) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = evalt::fuzz::write_input(data, size, ".bag");
  for (const bool salvage : {false, true}) {
    try {
      evalt::Ros1Bag bag(path, {.salvage = salvage});
      std::vector<std::size_t> all(bag.topics().size());
      std::iota(all.begin(), all.end(), std::size_t{0});
      bag.select(all);
      evalt::BagMessage message;
      while (bag.next(message))
        if (message.topic >= bag.topics().size()) std::abort();
      (void)bag.salvage_summary();
    } catch (const evalt::InputError&) {}
    try {
      evalt::BagReader reader(path, {.salvage = salvage});
      const cv::Size sensor = reader.resolution();
      evalt::EventBuffer batch;
      std::int64_t last_t = INT64_MIN;
      while (reader.read(batch)) {
        for (const evalt::Event& e : batch) {
          // Inside the declared sensor, in time order.
          if (e.x >= sensor.width || e.y >= sensor.height || e.t < last_t) std::abort();
          last_t = e.t;
        }
      }
      check_order(reader.imu());
      check_order(reader.poses());
      check_order(reader.ranges());
      (void)reader.summarize();
    } catch (const evalt::InputError&) {
    } catch (const evalt::ConfigError&) {}
  }
  return 0;
}
