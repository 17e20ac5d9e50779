// Fuzz target: Prophesee DAT files, strict and salvaging. Anything but data or an
// `InputError` is a finding, as is an event outside the sensor or out of order.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "evalt/core/error.hpp"
#include "evalt/io/events/prophesee_dat.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = evalt::fuzz::write_input(data, size, ".dat");
  for (const bool salvage : {false, true}) {
    for (const std::size_t batch_size : {std::size_t{1} << 16, std::size_t{5}}) {
      try {
        evalt::PropheseeDatReader reader(path, {.salvage = salvage, .batch_size = batch_size});
        const cv::Size sensor = reader.resolution();
        evalt::EventBuffer batch;
        std::int64_t last_t = INT64_MIN;
        while (reader.read(batch)) {
          if (batch.empty() || batch.size() > batch_size) std::abort();
          for (const evalt::Event& e : batch) {
            if (e.x >= sensor.width || e.y >= sensor.height || e.t < last_t || e.polarity > 1) std::abort();
            last_t = e.t;
          }
        }
        (void)reader.summary();
      } catch (const evalt::InputError&) {}
    }
  }
  (void)evalt::is_prophesee_dat({data, size});
  return 0;
}
