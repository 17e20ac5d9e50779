// Fuzz target: jAER AEDAT 2.0 and libcaer AEDAT 3.1 files, strict and salvaging, through every
// reading call. Anything but data or an `InputError` (a crash, a sanitizer report, another
// exception) is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "evalt/core/error.hpp"
#include "evalt/io/events/jaer_aedat.hpp"
#include "fuzz_input.hpp"

namespace {

void read_through(const std::filesystem::path& path, const evalt::JaerAedatReaderConfig& config) {
  try {
    evalt::JaerAedatReader reader(path, config);
    const cv::Size sensor = reader.resolution();
    if (sensor.width <= 0 || sensor.height <= 0) std::abort();
    evalt::EventBuffer batch;
    std::int64_t last_t = INT64_MIN, seen = 0;
    while (reader.read(batch)) {
      if (batch.size() > config.batch_size) std::abort();
      for (const evalt::Event& e : batch) {
        // What the reader promises downstream: inside the sensor, in time order.
        if (e.x >= sensor.width || e.y >= sensor.height || e.t < last_t || e.polarity > 1) std::abort();
        last_t = e.t;
      }
      seen += static_cast<std::int64_t>(batch.size());
    }
    if (seen != reader.counts().events) std::abort();
    if (!config.salvage && !reader.salvage_summary().empty()) std::abort();
    evalt::fuzz::check_ordered(reader.imu());
    const evalt::JaerAedatInfo info = evalt::JaerAedatReader::describe(path, config);
    if (info.counts.events != seen || (seen > 0 && info.last_t < info.first_t)) std::abort();
  } catch (const evalt::InputError&) {}
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)evalt::is_jaer_aedat(std::span<const std::uint8_t>(data, size));
  const auto path = evalt::fuzz::write_input(data, size, ".aedat");
  for (const bool salvage : {false, true}) read_through(path, {.salvage = salvage, .batch_size = 1000});
  // Files whose header names no known chip are read as a DAVIS346, timestamp resets stitched.
  read_through(path, {.chip = evalt::JaerChip::davis346, .salvage = true, .stitch_timestamp_resets = true});
  return 0;
}
