// Fuzz target: the IMU, telemetry and ground-truth CSV readers, the first byte choosing which.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "evalt/core/error.hpp"
#include "evalt/io/flights/sample_csv.hpp"
#include "fuzz_input.hpp"

using evalt::fuzz::check_ordered;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const auto path = evalt::fuzz::write_input(data + 1, size - 1, ".csv");
  try {
    switch (data[0] % 3) {
      case 0:
        check_ordered(evalt::read_imu_csv(path));
        break;
      case 1:
        check_ordered(evalt::read_telemetry_csv(path));
        break;
      default:
        check_ordered(evalt::read_ground_truth_csv(path));
    }
  } catch (const evalt::InputError&) {}
  return 0;
}
